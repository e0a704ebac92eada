"""The FMU's shared library through plain ctypes, the way a careless or hostile importer
calls it: every argument can be chosen, NULL included. Statuses are returned, never raised.
With FMU_PLATFORM set (win64, win32, linux32, aarch64-linux) the library of that platform is
called instead, through fmu-bridge under wine or qemu (remote_fmu.py, platform_table.py); with
FMU_BRIDGE=1 the linux64 library goes through the bridge too (the bridge's own test)."""
import ctypes as C
import os
import pathlib
import tempfile
import zipfile

from fmpy import read_model_description

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
CO_SIMULATION, MODEL_EXCHANGE = 1, 0
LAST_SUCCESSFUL_TIME, TERMINATED = 2, 3

LOGGER = C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)


class Callbacks(C.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", C.c_void_p),
                ("freeMemory", C.c_void_p), ("stepFinished", C.c_void_p),
                ("componentEnvironment", C.c_void_p)]


class EventInfo(C.Structure):
    _fields_ = [("newDiscreteStatesNeeded", C.c_int), ("terminateSimulation", C.c_int),
                ("nominalsOfContinuousStatesChanged", C.c_int),
                ("valuesOfContinuousStatesChanged", C.c_int),
                ("nextEventTimeDefined", C.c_int), ("nextEventTime", C.c_double)]


P, VR, U = C.c_void_p, C.POINTER(C.c_uint), C.c_size_t
D = C.POINTER(C.c_double)
SIGNATURES = {
    "fmi2GetTypesPlatform": (C.c_char_p, []),
    "fmi2GetVersion": (C.c_char_p, []),
    "fmi2SetDebugLogging": (C.c_int, [P, C.c_int, U, C.POINTER(C.c_char_p)]),
    "fmi2Instantiate": (P, [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p, C.POINTER(Callbacks),
                            C.c_int, C.c_int]),
    "fmi2FreeInstance": (None, [P]),
    "fmi2SetupExperiment": (C.c_int, [P, C.c_int, C.c_double, C.c_double, C.c_int, C.c_double]),
    "fmi2EnterInitializationMode": (C.c_int, [P]),
    "fmi2ExitInitializationMode": (C.c_int, [P]),
    "fmi2Terminate": (C.c_int, [P]),
    "fmi2Reset": (C.c_int, [P]),
    "fmi2GetReal": (C.c_int, [P, VR, U, C.POINTER(C.c_double)]),
    "fmi2GetInteger": (C.c_int, [P, VR, U, C.POINTER(C.c_int)]),
    "fmi2GetBoolean": (C.c_int, [P, VR, U, C.POINTER(C.c_int)]),
    "fmi2GetString": (C.c_int, [P, VR, U, C.POINTER(C.c_char_p)]),
    "fmi2SetReal": (C.c_int, [P, VR, U, C.POINTER(C.c_double)]),
    "fmi2SetInteger": (C.c_int, [P, VR, U, C.POINTER(C.c_int)]),
    "fmi2SetBoolean": (C.c_int, [P, VR, U, C.POINTER(C.c_int)]),
    "fmi2SetString": (C.c_int, [P, VR, U, C.POINTER(C.c_char_p)]),
    "fmi2GetFMUstate": (C.c_int, [P, C.POINTER(P)]),
    "fmi2SetFMUstate": (C.c_int, [P, P]),
    "fmi2FreeFMUstate": (C.c_int, [P, C.POINTER(P)]),
    "fmi2SerializedFMUstateSize": (C.c_int, [P, P, C.POINTER(C.c_size_t)]),
    "fmi2SerializeFMUstate": (C.c_int, [P, P, C.c_char_p, U]),
    "fmi2DeSerializeFMUstate": (C.c_int, [P, C.c_char_p, U, C.POINTER(P)]),
    "fmi2GetDirectionalDerivative": (C.c_int, [P, VR, U, VR, U, C.POINTER(C.c_double),
                                               C.POINTER(C.c_double)]),
    "fmi2SetRealInputDerivatives": (C.c_int, [P, VR, U, C.POINTER(C.c_int),
                                              C.POINTER(C.c_double)]),
    "fmi2GetRealOutputDerivatives": (C.c_int, [P, VR, U, C.POINTER(C.c_int),
                                               C.POINTER(C.c_double)]),
    "fmi2DoStep": (C.c_int, [P, C.c_double, C.c_double, C.c_int]),
    "fmi2CancelStep": (C.c_int, [P]),
    "fmi2GetStatus": (C.c_int, [P, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetRealStatus": (C.c_int, [P, C.c_int, C.POINTER(C.c_double)]),
    "fmi2GetIntegerStatus": (C.c_int, [P, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetBooleanStatus": (C.c_int, [P, C.c_int, C.POINTER(C.c_int)]),
    "fmi2GetStringStatus": (C.c_int, [P, C.c_int, C.POINTER(C.c_char_p)]),
    "fmi2EnterEventMode": (C.c_int, [P]),
    "fmi2NewDiscreteStates": (C.c_int, [P, C.POINTER(EventInfo)]),
    "fmi2EnterContinuousTimeMode": (C.c_int, [P]),
    "fmi2CompletedIntegratorStep": (C.c_int, [P, C.c_int, C.POINTER(C.c_int),
                                              C.POINTER(C.c_int)]),
    "fmi2SetTime": (C.c_int, [P, C.c_double]),
    "fmi2SetContinuousStates": (C.c_int, [P, D, U]),
    "fmi2GetDerivatives": (C.c_int, [P, D, U]),
    "fmi2GetEventIndicators": (C.c_int, [P, D, U]),
    "fmi2GetContinuousStates": (C.c_int, [P, D, U]),
    "fmi2GetNominalsOfContinuousStates": (C.c_int, [P, D, U]),
}


def vrs(*values):
    return (C.c_uint * len(values))(*values)


def reals(*values):
    return (C.c_double * len(values))(*values)


class Library:
    """The extracted FMU: its model description and its shared library."""

    def __init__(self, fmu_path):
        # removed when the process ends (the case subprocesses keep one Library to the end)
        self._unpacked = tempfile.TemporaryDirectory()
        self.dir = pathlib.Path(self._unpacked.name)
        zipfile.ZipFile(fmu_path).extractall(self.dir)
        self.md = read_model_description(fmu_path)
        platform = os.environ.get("FMU_PLATFORM", "linux64")
        identifier = self.md.coSimulation.modelIdentifier
        if platform == "linux64" and not os.environ.get("FMU_BRIDGE"):
            self.dll = C.CDLL(str(self.dir / "binaries" / "linux64" / f"{identifier}.so"))
            for name, (res, args) in SIGNATURES.items():
                f = getattr(self.dll, name)
                f.restype, f.argtypes = res, args
        else:
            import platform_table as platforms
            from remote_fmu import RemoteLibrary
            library = platforms.library_in(self.dir, platform, identifier)
            self.dll = RemoteLibrary(platforms.command(platform, "fmu-bridge", library),
                                     SIGNATURES, env=platforms.environment(platform))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.nx = len(self.md.derivatives)
        self.nz = self.md.numberOfEventIndicators
        self.messages = []
        self.logger = LOGGER(self._log)

    def _log(self, env, name, status, category, message):
        self.messages.append((env, name, status, category and category.decode(),
                              message and message.decode()))

    def text(self):
        return "\n".join(m[4] or "" for m in self.messages)

    def callbacks(self, env=None, logger=True):
        cb = Callbacks()
        if logger:
            cb.logger = self.logger
        cb.componentEnvironment = env
        return cb

    def instantiate(self, name=b"robot", guid=None, kind=CO_SIMULATION, logging_on=0,
                    resources=None):
        """fmi2Instantiate; `resources` the fmuResourceLocation (bytes), NULL by default."""
        self._cb = self.callbacks()
        guid = self.md.guid.encode() if guid is None else guid
        return self.dll.fmi2Instantiate(name, kind, guid, resources, C.byref(self._cb), 0,
                                        logging_on)


class Instance:
    """One instance with shorthand calls; `s.f("fmi2Reset")` calls with the component first."""

    def __init__(self, lib, name=b"robot", logging_on=0, kind=CO_SIMULATION, resources=None):
        self.lib, self.dll = lib, lib.dll
        self.c = lib.instantiate(name=name, logging_on=logging_on, kind=kind,
                                 resources=resources)
        assert self.c, lib.text()

    def f(self, name, *args):
        return getattr(self.dll, name)(self.c, *args)

    def get(self, *names):
        out = (C.c_double * len(names))()
        status = self.f("fmi2GetReal", vrs(*[self.lib.vr[n] for n in names]), len(names), out)
        assert status == OK, (status, self.lib.text())
        return list(out)

    def set(self, **values):
        names = list(values)
        return self.f("fmi2SetReal", vrs(*[self.lib.vr[n] for n in names]), len(names),
                      reals(*[values[n] for n in names]))

    def initialize(self, stop=None, **values):
        assert self.f("fmi2SetupExperiment", 0, 0.0, 0.0, stop is not None,
                      stop or 0.0) == OK
        if values:
            assert self.set(**values) == OK, self.lib.text()
        assert self.f("fmi2EnterInitializationMode") == OK
        status = self.f("fmi2ExitInitializationMode")
        assert status == OK, self.lib.text()

    def step(self, t, h):
        return self.f("fmi2DoStep", t, h, 1)

    def save(self):
        """fmi2GetFMUstate, then fmi2SerializeFMUstate of it: (the state, its bytes)."""
        state = C.c_void_p()
        assert self.f("fmi2GetFMUstate", C.byref(state)) == OK, self.lib.text()
        size = C.c_size_t()
        assert self.f("fmi2SerializedFMUstateSize", state, C.byref(size)) == OK
        buf = C.create_string_buffer(size.value)
        assert self.f("fmi2SerializeFMUstate", state, buf, size.value) == OK
        return state, buf.raw

    def to_continuous_time_mode(self):
        """Model Exchange: event mode after initialization, one event iteration, then
        continuous-time mode (section 3.2.3)."""
        info = EventInfo()
        assert self.f("fmi2NewDiscreteStates", C.byref(info)) == OK, self.lib.text()
        assert not info.newDiscreteStatesNeeded and not info.terminateSimulation
        assert self.f("fmi2EnterContinuousTimeMode") == OK

    def vector(self, name, n):
        """fmi2GetContinuousStates, fmi2GetDerivatives etc. into a new list."""
        out = (C.c_double * max(n, 1))()
        status = self.f(name, out, n)
        assert status == OK, (name, status, self.lib.text())
        return list(out)[:n]

    def free(self):
        self.dll.fmi2FreeInstance(self.c)
        self.c = None
