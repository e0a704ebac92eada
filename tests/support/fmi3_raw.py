"""An FMI 3.0 FMU's shared library through plain ctypes, the way a careless or hostile
importer calls it: every argument can be chosen, NULL included; statuses are returned, never
raised. SIGNATURES3 are the 75 functions of fmi3Functions.h (FMI 3.0.2), typed as the header
types them (fmi3Boolean is C bool; the hostile cases pass forged bytes through c_uint8
arrays)."""
import ctypes as C
import pathlib
import tempfile
import zipfile

from fmpy import read_model_description

from fmi2_raw import reals as doubles, vrs  # noqa: F401 (re-exported for fmi3_cases.py)

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
LOG3 = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)
P, U, B, D, I32 = C.c_void_p, C.c_size_t, C.c_bool, C.c_double, C.c_int32
VR, PD, PB, PU = C.POINTER(C.c_uint), C.POINTER(C.c_double), C.POINTER(C.c_bool), C.POINTER(U)
S = C.c_int
PU64 = C.POINTER(C.c_uint64)


def _typed(ctype):
    return (S, [P, VR, U, C.POINTER(ctype), U])


TYPES = {"Float32": C.c_float, "Float64": C.c_double, "Int8": C.c_int8, "UInt8": C.c_uint8,
         "Int16": C.c_int16, "UInt16": C.c_uint16, "Int32": C.c_int32, "UInt32": C.c_uint32,
         "Int64": C.c_int64, "UInt64": C.c_uint64, "Boolean": C.c_bool, "String": C.c_char_p}

SIGNATURES3 = {
    "fmi3GetVersion": (C.c_char_p, []),
    "fmi3SetDebugLogging": (S, [P, B, U, C.POINTER(C.c_char_p)]),
    "fmi3InstantiateModelExchange": (P, [C.c_char_p, C.c_char_p, C.c_char_p, B, B, P, LOG3]),
    "fmi3InstantiateCoSimulation": (P, [C.c_char_p, C.c_char_p, C.c_char_p, B, B, B, B, VR, U,
                                        P, LOG3, P]),
    "fmi3InstantiateScheduledExecution": (P, [C.c_char_p, C.c_char_p, C.c_char_p, B, B, P,
                                              LOG3, P, P, P]),
    "fmi3FreeInstance": (None, [P]),
    "fmi3EnterInitializationMode": (S, [P, B, D, D, B, D]),
    "fmi3ExitInitializationMode": (S, [P]),
    "fmi3EnterEventMode": (S, [P]),
    "fmi3Terminate": (S, [P]),
    "fmi3Reset": (S, [P]),
    **{f"fmi3Get{t}": _typed(c) for t, c in TYPES.items()},
    "fmi3GetBinary": (S, [P, VR, U, PU, C.POINTER(C.c_void_p), U]),
    "fmi3GetClock": (S, [P, VR, U, PB]),
    **{f"fmi3Set{t}": _typed(c) for t, c in TYPES.items()},
    "fmi3SetBinary": (S, [P, VR, U, PU, C.POINTER(C.c_void_p), U]),
    "fmi3SetClock": (S, [P, VR, U, PB]),
    "fmi3GetNumberOfVariableDependencies": (S, [P, C.c_uint, PU]),
    "fmi3GetVariableDependencies": (S, [P, C.c_uint, PU, VR, PU, C.POINTER(C.c_int), U]),
    "fmi3GetFMUState": (S, [P, C.POINTER(P)]),
    "fmi3SetFMUState": (S, [P, P]),
    "fmi3FreeFMUState": (S, [P, C.POINTER(P)]),
    "fmi3SerializedFMUStateSize": (S, [P, P, PU]),
    "fmi3SerializeFMUState": (S, [P, P, C.c_char_p, U]),
    "fmi3DeserializeFMUState": (S, [P, C.c_char_p, U, C.POINTER(P)]),
    "fmi3GetDirectionalDerivative": (S, [P, VR, U, VR, U, PD, U, PD, U]),
    "fmi3GetAdjointDerivative": (S, [P, VR, U, VR, U, PD, U, PD, U]),
    "fmi3EnterConfigurationMode": (S, [P]),
    "fmi3ExitConfigurationMode": (S, [P]),
    "fmi3GetIntervalDecimal": (S, [P, VR, U, PD, C.POINTER(C.c_int)]),
    "fmi3GetIntervalFraction": (S, [P, VR, U, PU64, PU64, C.POINTER(C.c_int)]),
    "fmi3GetShiftDecimal": (S, [P, VR, U, PD]),
    "fmi3GetShiftFraction": (S, [P, VR, U, PU64, PU64]),
    "fmi3SetIntervalDecimal": (S, [P, VR, U, PD]),
    "fmi3SetIntervalFraction": (S, [P, VR, U, PU64, PU64]),
    "fmi3SetShiftDecimal": (S, [P, VR, U, PD]),
    "fmi3SetShiftFraction": (S, [P, VR, U, PU64, PU64]),
    "fmi3EvaluateDiscreteStates": (S, [P]),
    "fmi3UpdateDiscreteStates": (S, [P, PB, PB, PB, PB, PB, PD]),
    "fmi3EnterContinuousTimeMode": (S, [P]),
    "fmi3CompletedIntegratorStep": (S, [P, B, PB, PB]),
    "fmi3SetTime": (S, [P, D]),
    "fmi3SetContinuousStates": (S, [P, PD, U]),
    "fmi3GetContinuousStateDerivatives": (S, [P, PD, U]),
    "fmi3GetEventIndicators": (S, [P, PD, U]),
    "fmi3GetContinuousStates": (S, [P, PD, U]),
    "fmi3GetNominalsOfContinuousStates": (S, [P, PD, U]),
    "fmi3GetNumberOfEventIndicators": (S, [P, PU]),
    "fmi3GetNumberOfContinuousStates": (S, [P, PU]),
    "fmi3EnterStepMode": (S, [P]),
    "fmi3GetOutputDerivatives": (S, [P, VR, U, C.POINTER(C.c_int32), PD, U]),
    "fmi3DoStep": (S, [P, D, D, B, PB, PB, PB, PD]),
    "fmi3ActivateModelPartition": (S, [P, C.c_uint, D]),
}
assert len(SIGNATURES3) == 75


class Library3:
    """The extracted FMI 3.0 FMU: its model description and its x86_64-linux library."""

    def __init__(self, fmu_path):
        # removed when the process ends (the case subprocesses keep one Library to the end)
        self._unpacked = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self._unpacked.name)
        zipfile.ZipFile(fmu_path).extractall(self.dir)
        self.md = read_model_description(fmu_path)
        self.identifier = self.md.coSimulation.modelIdentifier
        self.path = self.dir / "binaries" / "x86_64-linux" / f"{self.identifier}.so"
        self.dll = C.CDLL(str(self.path))
        for name, (res, args) in SIGNATURES3.items():
            f = getattr(self.dll, name)
            f.restype, f.argtypes = res, args
        self.variables = {v.name: v for v in self.md.modelVariables}
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.nx = len(self.md.derivatives)
        self.nz = len(self.md.eventIndicators)
        self.messages = []
        self.logger = LOG3(self._log)

    def _log(self, env, status, category, message):
        self.messages.append((env, status, category and category.decode(),
                              message and message.decode()))

    def text(self):
        return "\n".join(m[3] or "" for m in self.messages)

    def token(self):
        return self.md.instantiationToken.encode()

    def co_simulation(self, name=b"robot", token=..., logging_on=True, event_mode=False,
                      early_return=False, env=None):
        token = self.token() if token is ... else token
        return self.dll.fmi3InstantiateCoSimulation(name, token, None, False, logging_on,
                                                    event_mode, early_return, None, 0, env,
                                                    self.logger, None)

    def model_exchange(self, name=b"robot", token=..., logging_on=True, env=None):
        token = self.token() if token is ... else token
        return self.dll.fmi3InstantiateModelExchange(name, token, None, False, logging_on, env,
                                                     self.logger)


class Instance3:
    """One instance with shorthand calls; `s.f("fmi3Reset")` calls with the instance first."""

    def __init__(self, lib, kind="cs", **options):
        self.lib, self.dll = lib, lib.dll
        self.c = lib.co_simulation(**options) if kind == "cs" else lib.model_exchange(**options)
        assert self.c, lib.text()

    def f(self, name, *args):
        return getattr(self.dll, name)(self.c, *args)

    def get(self, *names):
        out = (C.c_double * len(names))()
        refs = vrs(*[self.lib.vr[n] for n in names])
        status = self.f("fmi3GetFloat64", refs, len(names), out, len(names))
        assert status == OK, (status, self.lib.text())
        return list(out)

    def set(self, **values):
        """Each value with its type's function; the worst status."""
        worst = OK
        for name, value in values.items():
            var = self.lib.variables[name]
            ctype = {"Float64": C.c_double, "Int32": C.c_int32, "Boolean": C.c_bool}[var.type]
            status = self.f(f"fmi3Set{var.type}", vrs(var.valueReference), 1,
                            (ctype * 1)(value), 1)
            worst = max(worst, status)
        return worst

    def initialize(self, stop=None, **values):
        if values:
            assert self.set(**values) == OK, self.lib.text()
        status = self.f("fmi3EnterInitializationMode", False, 0.0, 0.0, stop is not None,
                        stop or 0.0)
        assert status == OK, self.lib.text()
        status = self.f("fmi3ExitInitializationMode")
        assert status == OK, self.lib.text()

    def step(self, t, h):
        """fmi3DoStep: (status, eventHandlingNeeded, terminateSimulation, earlyReturn,
        lastSuccessfulTime)."""
        flags = [C.c_bool(), C.c_bool(), C.c_bool()]
        last = C.c_double(-1.0)
        status = self.f("fmi3DoStep", t, h, True, *map(C.byref, flags), C.byref(last))
        return (status, *(f.value for f in flags), last.value)

    def save(self):
        """fmi3GetFMUState, then fmi3SerializeFMUState of it: (the state, its bytes)."""
        state = C.c_void_p()
        assert self.f("fmi3GetFMUState", C.byref(state)) == OK, self.lib.text()
        size = C.c_size_t()
        assert self.f("fmi3SerializedFMUStateSize", state, C.byref(size)) == OK
        buf = C.create_string_buffer(size.value)
        assert self.f("fmi3SerializeFMUState", state, buf, size.value) == OK
        return state, buf.raw

    def update_discrete_states(self):
        flags = [C.c_bool() for _ in range(5)]
        next_time = C.c_double()
        status = self.f("fmi3UpdateDiscreteStates", *map(C.byref, flags), C.byref(next_time))
        return (status, *(f.value for f in flags), next_time.value)

    def to_continuous_time_mode(self):
        status, needed, terminate, *_ = self.update_discrete_states()
        assert status == OK and not needed and not terminate, self.lib.text()
        assert self.f("fmi3EnterContinuousTimeMode") == OK

    def vector(self, name, n):
        out = (C.c_double * max(n, 1))()
        status = self.f(name, out, n)
        assert status == OK, (name, status, self.lib.text())
        return list(out)[:n]

    def free(self):
        self.dll.fmi3FreeInstance(self.c)
        self.c = None
