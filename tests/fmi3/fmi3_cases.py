"""Hostile and careless calls on the raw FMI 3.0 C ABI of a built FMI 3.0 FMU. Run as
`python fmi3_cases.py FMU CASE`; test_fmi3.py runs each case in its own process so that a
crash shows up as a failed test. Each case asserts the status the standard asks for, the
message the importer's logger receives, and how the instance goes on: under FMI 3.0 every
fmi3Error enters Terminated (section 2.3.1), from which fmi3Reset and fmi3SetFMUState
recover."""
import ctypes as C
import json
import math
import re
import threading

from fmi3_raw import (DISCARD, ERROR, OK, SIGNATURES3, WARNING, Instance3, Library3,
                      doubles, vrs)
from paths import FMUS as FMUS_DIR

NULL = None
TABLES = FMUS_DIR / "calling-sequence.json"


def needs(*names):
    """The case is about these variables (or, by a type's name, a variable of that type):
    test_fmi3_cases.py skips it, saying so, on an FMU that has not all of them."""
    def mark(case):
        case.needs = names
        return case
    return mark


def expect_error(lib, status, *fragments):
    assert status == ERROR, (status, lib.text())
    text = lib.messages[-1][3]
    assert lib.messages[-1][1:3] == (ERROR, "logStatusError"), lib.messages[-1]
    for f in fragments:
        assert f in text, (f, text)


def case_null_or_forged_instance_in_every_function(lib):
    """Every function that takes an instance, called with NULL and with a made-up handle and
    NULL or zero for everything else: fmi3Error (fmi3FreeInstance: nothing), no crash."""
    for instance in (None, 0x1234_5678, 0xFA5E_0000_0000_0001):
        for name, (res, args) in SIGNATURES3.items():
            if not args or args[0] is not C.c_void_p or name.startswith("fmi3Instantiate"):
                continue
            zeros = [_zero(a) for a in args[1:]]
            status = getattr(lib.dll, name)(instance, *zeros)
            if res is None:
                assert status is None
            else:
                assert status == ERROR, (name, instance, status)


def _zero(ctype):
    """NULL for a pointer or callback, else the type's zero."""
    pointer = ctype in (C.c_void_p, C.c_char_p) or issubclass(ctype, C._Pointer)
    callback = hasattr(ctype, "_restype_")
    return None if pointer or callback else ctype()


def case_instantiate_refuses_bad_arguments_with_a_message(lib):
    for name in (NULL, b"", b"   "):
        assert not lib.co_simulation(name=name)
        assert "instanceName is NULL, empty or blank" in lib.messages[-1][3]
    assert not lib.co_simulation(token=b"{not-this-fmu}")
    assert "instantiationToken {not-this-fmu} does not match" in lib.messages[-1][3]
    assert not lib.model_exchange(token=NULL)
    assert "instantiationToken is NULL" in lib.messages[-1][3]
    env = C.c_void_p(0xE57)
    assert not lib.dll.fmi3InstantiateScheduledExecution(b"se", lib.token(), None, False, True,
                                                         env, lib.logger, None, None, None)
    assert lib.messages[-1][0] == 0xE57, "the instanceEnvironment reaches the logger"
    assert "not Scheduled Execution" in lib.messages[-1][3]
    # no logger at all: NULL, no crash
    assert not lib.dll.fmi3InstantiateCoSimulation(b"x", b"bad", None, False, True, False,
                                                   False, None, 0, None, C.cast(None, type(
                                                       lib.logger)), None)
    s = Instance3(lib)
    assert lib.dll.fmi3GetVersion() == b"3.0"
    s.free()


def case_arrays_null_or_of_the_wrong_length_are_refused(lib):
    x = lib.vr["x"]
    for call in (
        lambda s: s.f("fmi3GetFloat64", NULL, 2, doubles(0, 0), 2),
        lambda s: s.f("fmi3GetFloat64", vrs(x), 1, NULL, 1),
        lambda s: s.f("fmi3GetFloat64", vrs(x, x), 2, doubles(0, 0), 1),
        lambda s: s.f("fmi3SetFloat64", vrs(x), 1, doubles(1), 2),
        lambda s: s.f("fmi3GetContinuousStates", NULL, lib.nx),
    ):
        s = Instance3(lib)
        s.initialize()
        status = call(s)
        assert status == ERROR, (status, lib.text())
        assert re.search(r"NULL, misaligned or too long|nValues = \d|a ModelExchange function",
                         lib.messages[-1][3]), lib.messages[-1][3]
        s.free()
    s = Instance3(lib)
    s.initialize()
    assert s.f("fmi3GetFloat64", vrs(), 0, NULL, 0) == OK, "nothing to read is fine"
    s.free()


def case_an_error_enters_terminated_and_reset_or_a_saved_state_recovers(lib):
    s = Instance3(lib)
    s.initialize()
    assert s.step(0.0, 0.01)[0] == OK
    saved, _ = s.save()
    expect_error(lib, s.f("fmi3GetFloat64", vrs(99999), 1, doubles(0), 1),
                 "unknown value reference 99999")
    expect_error(lib, s.step(0.01, 0.01)[0], "not allowed in state Terminated")
    assert math.isfinite(s.get("x")[0]), "Terminated still answers Get (for debugging)"
    assert s.f("fmi3SetFMUState", saved) == OK
    assert s.step(0.01, 0.01)[0] == OK, "the saved state is in Step Mode again"
    expect_error(lib, s.f("fmi3EnterInitializationMode", False, 0.0, 0.0, False, 0.0),
                 "not allowed in state Step Mode")
    assert s.f("fmi3Reset") == OK
    s.initialize()
    assert s.step(0.0, 0.01)[0] == OK
    assert s.f("fmi3FreeFMUState", C.byref(saved)) == OK and not saved.value
    s.free()


def case_value_references_types_and_time(lib):
    s = Instance3(lib)
    s.initialize()
    x = lib.vr["x"]
    first_real = next(v for v in lib.md.modelVariables if v.type == "Float64"
                      and v.causality != "independent")
    for name, ctype in (("Int32", C.c_int32), ("Boolean", C.c_bool)):
        t = Instance3(lib)
        t.initialize()
        status = t.f(f"fmi3Get{name}", vrs(first_real.valueReference), 1, (ctype * 1)(), 1)
        expect_error(lib, status, f"is Real {first_real.name}")
        t.free()
    for name in ("Float32", "Int8", "UInt64", "String"):
        t = Instance3(lib)
        t.initialize()
        ctype = {"Float32": C.c_float, "Int8": C.c_int8, "UInt64": C.c_uint64,
                 "String": C.c_char_p}[name]
        assert t.f(f"fmi3Get{name}", vrs(), 0, (ctype * 1)(), 0) == OK
        expect_error(lib, t.f(f"fmi3Get{name}", vrs(x), 1, (ctype * 1)(), 1), "not " + name)
        t.free()
    time = lib.vr["time"]
    assert time == len(lib.md.modelVariables) - 1, "time comes after the model's variables"
    assert s.step(0.0, 0.25)[0] == OK
    out = doubles(0, 0)
    assert s.f("fmi3GetFloat64", vrs(time, x), 2, out, 2) == OK
    assert out[0] == 0.25 and out[1] == s.get("x")[0]
    expect_error(lib, s.f("fmi3SetFloat64", vrs(time), 1, doubles(1.0), 1),
                 "time, the independent variable")
    s.free()


def case_non_finite_and_forbidden_values_are_refused(lib):
    inputs = [v.name for v in lib.md.modelVariables if v.causality == "input"]
    params = [v.name for v in lib.md.modelVariables
              if v.causality == "parameter" and v.type == "Float64"]
    for name in inputs + params[:3]:
        for bad in (math.nan, math.inf, -math.inf):
            s = Instance3(lib)
            before = s.f("fmi3GetFloat64", vrs(lib.vr[name]), 1, doubles(0), 1)
            assert before == OK, "Get in Instantiated gives the start value"
            expect_error(lib, s.set(**{name: bad}), f"{name} = ", "not a finite number")
            s.free()
    s = Instance3(lib)
    s.initialize()
    fixed = next(v.name for v in lib.md.modelVariables if v.causality == "parameter"
                 and v.variability == "fixed" and v.type == "Float64")
    expect_error(lib, s.set(**{fixed: 1.0}), f"{fixed} (Parameter, Fixed) cannot be set in "
                 "state Step Mode")
    s.free()


@needs("Boolean")  # a variable of that type
def case_booleans_are_bytes_and_any_nonzero_byte_is_true(lib):
    flags = [v.name for v in lib.md.modelVariables if v.type == "Boolean"]
    vr = lib.vr[flags[0]]
    s = Instance3(lib)
    forged = (C.c_uint8 * 1)(7)
    assert s.f("fmi3SetBoolean", vrs(vr), 1, C.cast(forged, C.POINTER(C.c_bool)), 1) == OK
    out = (C.c_uint8 * 1)(55)
    assert s.f("fmi3GetBoolean", vrs(vr), 1, C.cast(out, C.POINTER(C.c_bool)), 1) == OK
    assert out[0] == 1, "true is written as the byte 1"
    s.free()


def case_do_step_arguments_are_checked(lib):
    for args, fragment in (((0.0, 0.0), "must be finite and > 0"),
                           ((0.0, math.nan), "must be finite and > 0"),
                           ((0.5, 0.01), "currentCommunicationPoint = 0.5"),
                           ((0.0, 30.0), "passes the stop time 20")):
        s = Instance3(lib)
        s.initialize(stop=20.0)
        expect_error(lib, s.step(*args)[0], fragment)
        s.free()
    s = Instance3(lib)
    s.initialize()
    flags = [C.c_bool(), C.c_bool(), C.c_bool()]
    expect_error(lib, s.f("fmi3DoStep", 0.0, 0.01, True, C.byref(flags[0]), NULL,
                          C.byref(flags[1]), C.byref(C.c_double())), "terminateSimulation")
    s.free()


def aim_at_the_centre(s):
    """A heavy robot on a straight course through the circle's centre at t = 0.5 s (the
    FMI 2.0 suite's case)."""
    s.initialize(J=1e6, k1=1e-9, e_y_0=1.5, e_theta_0=math.pi / 2, e_omega_0=1.5)


@needs("e_y_0")
def case_singularity_ends_the_step_with_terminate_simulation_at_the_time_reached(lib):
    for early in (False, True):
        s = Instance3(lib, early_return=early)
        aim_at_the_centre(s)
        status, event, terminate, early_return, last = s.step(0.0, 1.0)
        assert status == WARNING and terminate and not event, (status, lib.text())
        assert early_return == early
        assert 0.45 < last <= 0.5, last
        assert lib.messages[-1][1:3] == (WARNING, "logStatusWarning")
        assert "1 - c_r e_y" in lib.messages[-1][3] and "terminateSimulation" in lib.messages[-1][3]
        values = s.get("x", "y", "theta", "e_y", "u2", "tau1")
        assert all(math.isfinite(v) for v in values), values
        assert s.f("fmi3Terminate") == OK
        s.free()


@needs("h_max")
def case_a_step_too_long_for_h_max_is_discard_and_changes_nothing(lib):
    s = Instance3(lib)
    s.initialize(h_max=1e-9)
    before = s.get("x", "y")
    status, _, terminate, _, last = s.step(0.0, 1e3)
    assert status == DISCARD and not terminate and last == 0.0, (status, lib.text())
    assert "more than 10000000" in lib.messages[-1][3]
    assert s.get("x", "y") == before, "fmi3Discard: the FMU is as before the call"
    assert s.step(0.0, 1e-4)[0] == OK, "a shorter step passes"
    s.free()
    # a step stopped midway (the solver's budget) cannot be a Discard: without early return
    # it is an error, with it an early return at the time reached
    for early in (False, True):
        s = Instance3(lib, early_return=early)
        s.initialize(h_max=1e-6)
        status, _, terminate, early_return, last = s.step(0.0, 10.0)
        assert "more than" in lib.messages[-1][3] and not terminate
        if early:
            assert status == WARNING and early_return and 0.0 < last < 10.0, lib.text()
            assert s.step(last, 0.01)[0] == OK, "it goes on from where it stopped"
        else:
            expect_error(lib, status, "earlyReturnAllowed is false")
        s.free()


def case_fmu_states_round_trip_and_foreign_or_corrupt_ones_are_refused(lib):
    s = Instance3(lib)
    s.initialize()
    for k in range(10):
        assert s.step(k * 0.01, 0.01)[0] == OK
    state, data = s.save()
    for k in range(10):
        assert s.step(0.1 + k * 0.01, 0.01)[0] == OK
    expected = s.get("x", "y")
    fresh = Instance3(lib, name=b"fresh")
    restored = C.c_void_p()
    assert fresh.f("fmi3DeserializeFMUState", data, len(data), C.byref(restored)) == OK
    assert fresh.f("fmi3SetFMUState", restored) == OK
    for k in range(10):
        assert fresh.step(0.1 + k * 0.01, 0.01)[0] == OK
    assert fresh.get("x", "y") == expected, "bit-identical continuation"
    # corrupt, truncated, foreign handle, another instance's handle
    bad = bytearray(data)
    bad[len(bad) // 2] ^= 0xFF
    t = Instance3(lib, name=b"t")
    out = C.c_void_p()
    expect_error(lib, t.f("fmi3DeserializeFMUState", bytes(bad), len(bad), C.byref(out)),
                 "checksum mismatch")
    t.f("fmi3Reset")
    expect_error(lib, t.f("fmi3DeserializeFMUState", data[:40], 40, C.byref(out)),
                 "truncated or corrupted")
    t.f("fmi3Reset")
    expect_error(lib, t.f("fmi3SetFMUState", C.c_void_p(0xDEAD_BEE0)), "not a live FMU state")
    t.f("fmi3Reset")
    expect_error(lib, t.f("fmi3SetFMUState", state), "belongs to another instance")
    t.free()
    fresh.free()
    s.free()


def case_an_fmi2_state_is_refused_by_an_fmi3_instance(lib):
    """The library serves both standards: a state taken and serialized through its FMI 2.0
    functions is refused by an FMI 3.0 instance, its handle too."""
    from fmi2_raw import Callbacks
    dll = lib.dll
    dll.fmi2Instantiate.restype = C.c_void_p
    dll.fmi2Instantiate.argtypes = [C.c_char_p, C.c_int, C.c_char_p, C.c_char_p,
                                    C.POINTER(Callbacks), C.c_int, C.c_int]
    for f in ("fmi2GetFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate",
              "fmi2FreeInstance"):
        getattr(dll, f).restype = C.c_int if f != "fmi2FreeInstance" else None
    cb = Callbacks()
    two = dll.fmi2Instantiate(b"two", 1, lib.token(), None, C.byref(cb), 0, 0)
    assert two
    state = C.c_void_p()
    assert dll.fmi2GetFMUstate(C.c_void_p(two), C.byref(state)) == OK
    size = C.c_size_t()
    assert dll.fmi2SerializedFMUstateSize(C.c_void_p(two), state, C.byref(size)) == OK
    buf = C.create_string_buffer(size.value)
    assert dll.fmi2SerializeFMUstate(C.c_void_p(two), state, buf, size.value) == OK
    s = Instance3(lib)
    out = C.c_void_p()
    expect_error(lib, s.f("fmi3DeserializeFMUState", buf.raw, size.value, C.byref(out)),
                 "serialized through Fmi2, this instance is Fmi3")
    assert s.f("fmi3Reset") == OK
    expect_error(lib, s.f("fmi3SetFMUState", state), "not a live FMU state")
    dll.fmi2FreeInstance(C.c_void_p(two))
    s.free()


def case_logging_off_calls_no_logger_and_categories_filter(lib):
    lib.messages.clear()
    s = Instance3(lib, logging_on=False)
    assert s.f("fmi3GetFloat64", vrs(99999), 1, doubles(0), 1) == ERROR
    assert lib.messages == [], "loggingOn = false: the logger is never called (section 2.3.1)"
    s.free()
    s = Instance3(lib, logging_on=True)
    cats = (C.c_char_p * 1)(b"logStatusError")
    assert s.f("fmi3SetDebugLogging", False, 1, cats) == OK
    assert s.f("fmi3GetFloat64", vrs(99999), 1, doubles(0), 1) == ERROR
    assert lib.messages == [], "logStatusError switched off"
    s.f("fmi3Reset")
    assert s.f("fmi3SetDebugLogging", True, 0, None) == OK, "every category again"
    bad = (C.c_char_p * 1)(b"noSuchCategory")
    expect_error(lib, s.f("fmi3SetDebugLogging", True, 1, bad), 'unknown log category')
    s.free()


def case_unsupported_functions_say_why(lib):
    for name, fragment in (("fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0"),
                           ("fmi3EnterConfigurationMode", "no structural parameters"),
                           ("fmi3GetNumberOfVariableDependencies", "PerElementDependencies")):
        t = Instance3(lib)
        t.initialize()
        args = [_zero(a) for a in SIGNATURES3[name][1][1:]]
        expect_error(lib, getattr(lib.dll, name)(t.c, *args), "not supported", fragment)
        t.free()


def _derivative(s, name, unknowns, knowns, seed, n_out=None):
    """fmi3GetDirectionalDerivative or fmi3GetAdjointDerivative: (status, sensitivity)."""
    n_out = (len(unknowns) if name.endswith("Directional") else len(knowns)) \
        if n_out is None else n_out
    out = doubles(*([7.0] * n_out))
    status = s.f(f"fmi3Get{name}Derivative", vrs(*unknowns), len(unknowns), vrs(*knowns),
                 len(knowns), doubles(*seed), len(seed), out, n_out)
    return status, list(out)


def case_partial_derivatives_are_checked_and_the_adjoint_is_the_transpose(lib):
    """fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative (FMI 3.0.2 section 2.2.11)
    in Model Exchange after initialization: the adjoint of a seed w is J^T w, so
    w . (J v) = (J^T w) . v to rounding for random v and w; time is a known nothing depends
    on; the lengths, NULL arrays, value references and the state are checked, each refusal
    fmi3Error with the reason, and fmi3Reset recovers."""
    import random
    rng = random.Random(26)
    unknowns = [u.variable.valueReference for u in lib.md.derivatives + lib.md.outputs]
    knowns = [u.variable.derivative.valueReference for u in lib.md.derivatives]
    knowns += [v.valueReference for v in lib.md.modelVariables if v.causality == "input"]
    time = max(v.valueReference for v in lib.md.modelVariables)
    s = Instance3(lib, "me")
    expect_error(lib, _derivative(s, "Directional", unknowns, knowns, [1.0] * len(knowns))[0],
                 "not allowed in state")
    s.f("fmi3Reset")
    s.initialize()
    assert s.f("fmi3EnterContinuousTimeMode") == OK, lib.text()
    for _ in range(3):
        v = [rng.uniform(-1, 1) for _ in knowns]
        w = [rng.uniform(-1, 1) for _ in unknowns]
        status, jv = _derivative(s, "Directional", unknowns, knowns, v)
        assert status == OK, lib.text()
        status, jtw = _derivative(s, "Adjoint", unknowns, knowns, w)
        assert status == OK, lib.text()
        left = sum(a * b for a, b in zip(w, jv))
        right = sum(a * b for a, b in zip(jtw, v))
        scale = sum(abs(a * b) for a, b in zip(w, jv)) + sum(abs(a * b) for a, b in zip(jtw, v))
        assert abs(left - right) <= 1e-13 * scale, (left, right)
        assert any(x != 0.0 for x in jv), "a Jacobian of zeros"
    status, column = _derivative(s, "Directional", unknowns, [time], [1.0])
    assert status == OK and column == [0.0] * len(unknowns), "autonomous: no time dependency"
    fixed = next(v.valueReference for v in lib.md.modelVariables
                 if v.causality == "parameter" and v.variability == "fixed"
                 and v.type == "Float64")
    for call, fragments in (
        (lambda: _derivative(s, "Directional", unknowns, knowns, [1.0]), ("nSeed = 1",)),
        (lambda: _derivative(s, "Adjoint", unknowns, knowns, [1.0] * len(unknowns), 1),
         ("nSensitivity = 1",)),
        (lambda: _derivative(s, "Directional", [99999], knowns[:1], [1.0]),
         ("unknown value reference 99999",)),
        (lambda: _derivative(s, "Adjoint", unknowns[:1], [fixed], [1.0]),
         ("is a fixed parameter", "Initialization Mode only")),
        (lambda: (s.f("fmi3GetDirectionalDerivative", NULL, 1, vrs(knowns[0]), 1,
                      doubles(1.0), 1, doubles(0.0), 1), None), ("unknowns is NULL",)),
        (lambda: (s.f("fmi3GetAdjointDerivative", vrs(unknowns[0]), 1, vrs(knowns[0]), 1,
                      doubles(1.0), 1, NULL, 1), None), ("sensitivity is NULL",)),
    ):
        status, out = call()
        expect_error(lib, status, *fragments)
        assert out is None or out == [7.0] * len(out), "a refusal writes nothing"
        assert s.f("fmi3Reset") == OK
        s.initialize()
        assert s.f("fmi3EnterContinuousTimeMode") == OK
    s.free()


def case_evaluate_discrete_states_is_ignored_in_event_mode(lib):
    """providesEvaluateDiscreteStates is false, so fmi3EvaluateDiscreteStates is ignored
    (FMI 3.0.2 section 2.3.5): fmi3OK in Event Mode, of Model Exchange and of Co-Simulation
    with eventModeUsed, and the instance goes on; outside Event Mode it is an illegal call."""
    for kind, options in (("me", {}), ("cs", {"event_mode": True})):
        s = Instance3(lib, kind, **options)
        s.initialize()
        assert s.f("fmi3EvaluateDiscreteStates") == OK, lib.text()
        status, needed, terminate, *_ = s.update_discrete_states()
        assert status == OK and not needed and not terminate, lib.text()
        if kind == "me":
            assert s.f("fmi3EnterContinuousTimeMode") == OK
        else:
            assert s.f("fmi3EnterStepMode") == OK
        expect_error(lib, s.f("fmi3EvaluateDiscreteStates"), "not allowed in state")
        s.free()


def case_an_event_mode_state_is_refused_by_an_instance_without_event_mode(lib):
    """A Co-Simulation state taken in Event Mode (eventModeUsed) restored into an instance
    made with eventModeUsed = false, which never enters Event Mode: fmi3Error with the
    reason, by handle (deserialized) alike; an instance with eventModeUsed takes it."""
    events = Instance3(lib, "cs", event_mode=True)
    events.initialize()
    state, raw = events.save()
    for event_mode, ok in ((False, False), (True, True)):
        s = Instance3(lib, "cs", event_mode=event_mode)
        s.initialize()
        copy = C.c_void_p()
        assert s.f("fmi3DeserializeFMUState", raw, len(raw), C.byref(copy)) == OK, lib.text()
        if ok:
            assert s.f("fmi3SetFMUState", copy) == OK, lib.text()
            assert s.f("fmi3EnterStepMode") == OK, "it is in Event Mode"
        else:
            expect_error(lib, s.f("fmi3SetFMUState", copy), "never enters", "eventModeUsed")
        assert s.f("fmi3Reset") == OK
        s.free()
    assert events.f("fmi3FreeFMUState", C.byref(state)) == OK
    events.free()


def case_continuous_states_are_set_by_value_reference(lib):
    """FMI 3.0.2 section 3.2.1 (Continuous-Time Mode: "Set continuous-time states x_c(t) |
    fmi3SetFloat64, fmi3SetContinuousStates") and section 2.3.5 (Event Mode: states with
    reinit false): fmi3SetFloat64 of a state changes the state vector; Co-Simulation
    refuses it (an output there)."""
    states = [d.variable.derivative for d in lib.md.derivatives]
    s = Instance3(lib, "me")
    s.initialize()
    for mode in ("Event Mode", "Continuous-Time Mode"):
        if mode == "Continuous-Time Mode":
            s.to_continuous_time_mode()
        x0 = s.vector("fmi3GetContinuousStates", lib.nx)
        x = list(x0)
        x[-1] += 1e-3
        vr = vrs(states[-1].valueReference)
        assert s.f("fmi3SetFloat64", vr, 1, doubles(x[-1]), 1) == OK, (mode, lib.text())
        assert s.vector("fmi3GetContinuousStates", lib.nx) == x, mode
        assert s.f("fmi3SetFloat64", vr, 1, doubles(x0[-1]), 1) == OK
        assert s.vector("fmi3GetContinuousStates", lib.nx) == x0, mode
    s.free()
    cs = Instance3(lib)
    cs.initialize()
    expect_error(lib, cs.f("fmi3SetFloat64", vrs(states[0].valueReference), 1, doubles(0.5), 1),
                 "cannot be set in state Step Mode")
    cs.free()


def calling_sequence_tables():
    """{"cs"|"me": (states, {function: set of states})}: the glue's FMI 3.0 calling-sequence
    tables, as build-fmu writes them from its masks (target/fmu/calling-sequence.json)."""
    tables = json.loads(TABLES.read_text())["fmi3"]
    return {kind: (t["states"], {f: set(s) for f, s in t["functions"].items()})
            for kind, t in (("cs", tables["CoSimulation"]), ("me", tables["ModelExchange"]))}


def drive(lib, kind, state, x0):
    s = Instance3(lib, kind, **({"event_mode": True} if kind == "cs" else {}))
    if state == "Instantiated":
        return s
    assert s.f("fmi3EnterInitializationMode", False, 0.0, 0.0, False, 0.0) == OK
    if state == "Initialization Mode":
        return s
    assert s.f("fmi3ExitInitializationMode") == OK
    if state == "Step Mode":
        assert s.f("fmi3EnterStepMode") == OK
    if state == "Continuous-Time Mode":
        s.to_continuous_time_mode()
    if state == "Terminated":
        assert s.f("fmi3Terminate") == OK
    return s


def valid_args(lib, s, name, x0):
    """Arguments a correct importer would pass."""
    b, d, n = C.c_bool(), C.c_double(), C.c_size_t()
    nx, nz = lib.nx, lib.nz
    simple = {
        "fmi3SetDebugLogging": (True, 0, None),
        "fmi3EnterInitializationMode": (False, 0.0, 0.0, False, 0.0),
        "fmi3GetFMUState": (C.byref(C.c_void_p()),),
        "fmi3FreeFMUState": (C.byref(C.c_void_p()),),
        "fmi3UpdateDiscreteStates": tuple(C.byref(C.c_bool()) for _ in range(5)) + (C.byref(d),),
        "fmi3CompletedIntegratorStep": (True, C.byref(b), C.byref(C.c_bool())),
        "fmi3SetTime": (0.0,),
        "fmi3SetContinuousStates": (doubles(*x0), nx),
        "fmi3GetContinuousStateDerivatives": ((C.c_double * nx)(), nx),
        "fmi3GetContinuousStates": ((C.c_double * nx)(), nx),
        "fmi3GetNominalsOfContinuousStates": ((C.c_double * nx)(), nx),
        "fmi3GetEventIndicators": ((C.c_double * max(nz, 1))(), nz),
        "fmi3GetNumberOfEventIndicators": (C.byref(n),),
        "fmi3GetNumberOfContinuousStates": (C.byref(n),),
        "fmi3DoStep": (0.0, 0.01, True, C.byref(b), C.byref(C.c_bool()), C.byref(C.c_bool()),
                       C.byref(d)),
    }
    if name in simple:
        return simple[name]
    if name in ("fmi3SetFMUState", "fmi3SerializedFMUStateSize", "fmi3SerializeFMUState",
                "fmi3DeserializeFMUState"):
        state, data = s.save()
        return {"fmi3SetFMUState": (state,),
                "fmi3SerializedFMUStateSize": (state, C.byref(C.c_size_t())),
                "fmi3SerializeFMUState": (state, C.create_string_buffer(len(data)), len(data)),
                "fmi3DeserializeFMUState": (data, len(data), C.byref(C.c_void_p()))}[name]
    args = SIGNATURES3[name][1][1:]
    if len(args) >= 2 and args[1] is C.c_size_t and name[4:7] in ("Get", "Set"):
        # typed Get/Set, clocks, intervals, shifts: no value references, empty buffers
        return (vrs(), 0, *[_buffer(a) for a in args[2:]])
    return tuple(_zero(a) for a in args)


def _buffer(ctype):
    if ctype is C.c_size_t:
        return 0
    if issubclass(ctype, C._Pointer):
        return (ctype._type_ * 1)()
    return _zero(ctype)


def check_table(lib, kind):
    states, rows = calling_sequence_tables()[kind]
    x0 = []
    if kind == "me":
        s = drive(lib, "me", "Event Mode", None)
        x0 = s.vector("fmi3GetContinuousStates", lib.nx)
        s.free()
    checked = 0
    for name, allowed in rows.items():
        if name == "fmi3FreeInstance":
            continue
        for state in states:
            if state == "fatal":
                continue
            s = drive(lib, kind, state, x0)
            lib.messages.clear()
            status = getattr(lib.dll, name)(s.c, *valid_args(lib, s, name, x0))
            text = lib.messages[-1][3] if lib.messages else ""
            if state in allowed:
                assert "not allowed in state" not in text, (name, state, text)
                assert status in (OK, WARNING) or "not supported" in text or "not Clock" in text \
                    or "no variables" in text, (name, state, status, text)
            else:
                assert status == ERROR and "not allowed in state" in text or \
                    "function, but this instance" in text, (name, state, status, text)
            checked += 1
            s.free()
    assert checked > 200, checked


def case_model_exchange_computes_nothing_past_the_stop_time(lib):
    """FMI 3.0.2 section 2.3.2: computing past stopTime is an error. fmi3SetTime(1.5) with
    stopTime = 1 is refused (and, as every fmi3Error, enters Terminated: section 2.3.1);
    a solver's look-ahead of up to 1/50 of the run (fmpy's CVode) is allowed; fmi3Reset
    recovers; without a stop time any finite time is allowed."""
    nx = lib.nx
    s = Instance3(lib, "me")
    s.initialize(stop=1.0)
    s.to_continuous_time_mode()
    assert s.f("fmi3SetTime", 1.0 + 0.99 / 50) == OK, lib.text()
    x = s.vector("fmi3GetContinuousStates", nx)
    expect_error(lib, s.f("fmi3SetTime", 1.5),
                 "fmi3SetTime: time = 1.5 is past the stop time 1 of the experiment",
                 "the time stays 1.0198")
    assert s.vector("fmi3GetContinuousStates", nx) == x, "the refusal changed nothing"
    expect_error(lib, s.f("fmi3SetTime", 1.0), "not allowed in state Terminated")
    assert s.f("fmi3Reset") == OK
    s.initialize()
    s.to_continuous_time_mode()
    assert s.f("fmi3SetTime", 1e9) == OK, "no stop time defined: no limit"
    s.free()


def case_every_co_simulation_function_in_every_state_follows_the_table(lib):
    check_table(lib, "cs")


def case_every_model_exchange_function_in_every_state_follows_the_table(lib):
    check_table(lib, "me")


def run_to(s, t_end, h):
    t, k = 0.0, 0
    while t < t_end - 1e-12:
        status = s.step(t, h)[0]
        assert status == OK, status
        k += 1
        t = k * h
    return s.get(*[v for v in ("x", "y", "theta", "tau1", "rho_hat") if v in s.lib.vr])


def case_many_instances_stepped_from_threads_never_affect_each_other(lib):
    ref = Instance3(lib, name=b"reference")
    ref.initialize()
    expected = run_to(ref, 2.0, 0.01)
    ref.free()
    instances = [Instance3(lib, name=f"robot{k}".encode()) for k in range(8)]
    other = {"k1": 3.0} if "k1" in lib.vr else {}
    for k, s in enumerate(instances):
        s.initialize(**(other if k % 2 else {}))
    results = {}

    def work(k, s):
        results[k] = run_to(s, 2.0, 0.01)

    threads = [threading.Thread(target=work, args=(k, s)) for k, s in enumerate(instances)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in range(0, 8, 2):
        assert results[k] == expected, k
    if other:
        assert results[1] == results[3] == results[5] == results[7] != expected
    for s in instances:
        s.free()


def case_a_call_from_the_logger_callback_is_refused_and_the_running_call_completes(lib):
    box = {}

    def reenter(env, status, category, message):
        if "box" not in box:
            box["box"] = True
            box["inner"] = lib.dll.fmi3Reset(box["c"])

    logger = type(lib.logger)(reenter)
    c = lib.dll.fmi3InstantiateCoSimulation(b"re", lib.token(), None, False, True, False,
                                            False, None, 0, None, logger, None)
    box["c"] = c
    # an unknown value reference logs an error: the logger calls fmi3Reset inside
    assert lib.dll.fmi3GetFloat64(c, vrs(99999), 1, doubles(0), 1) == ERROR
    assert box["inner"] == ERROR, "the overlapping call is refused"
    assert lib.dll.fmi3Reset(c) == OK, "the instance is alive and idle"
    lib.dll.fmi3FreeInstance(c)


@needs("path_file")  # DiffDrivePlant has no String (its refusals: value_references...)
def case_strings_are_copied_checked_and_stay_valid_until_the_next_get(lib):
    """fmi3SetString copies; fmi3GetString's pointers stay valid until the next GetString;
    NULL and invalid UTF-8 are refused by index, nValues must match; a megabyte string is
    kept; the fixed path_file cannot be set once initialized; FMU states carry it."""
    s = Instance3(lib)
    vr = vrs(lib.vr["path_file"])
    out = (C.c_char_p * 1)()
    assert s.f("fmi3GetString", vr, 1, out, 1) == OK and out[0] == b""
    given = C.create_string_buffer(b"road.xodr")
    assert s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(C.addressof(given)), 1) == OK
    C.memset(given, ord("x"), 9)
    del given
    assert s.f("fmi3GetString", vr, 1, out, 1) == OK and out[0] == b"road.xodr"
    pointer = C.cast(out, C.POINTER(C.c_void_p))[0]
    assert s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(b"other.csv"), 1) == OK
    assert C.string_at(pointer) == b"road.xodr", "valid until the next fmi3GetString"
    expect_error(lib, s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(None), 1),
                 "values[0] is NULL")
    s.free()
    s = Instance3(lib)
    expect_error(lib, s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(b"\xff.csv"), 1),
                 "values[0] is not UTF-8")
    s.free()
    s = Instance3(lib)
    expect_error(lib, s.f("fmi3SetString", vr, 1, (C.c_char_p * 2)(b"a", b"b"), 2),
                 "nValues = 2")
    s.free()
    s = Instance3(lib)
    big = b"d/" * (2**19) + b"road.xodr"
    assert s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(big), 1) == OK
    assert s.f("fmi3GetString", vr, 1, out, 1) == OK and out[0] == big
    state = C.c_void_p()
    assert s.f("fmi3GetFMUState", C.byref(state)) == OK
    assert s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(b"later.xodr"), 1) == OK
    assert s.f("fmi3SetFMUState", state) == OK
    assert s.f("fmi3GetString", vr, 1, out, 1) == OK and out[0] == big, "the state's string"
    assert s.f("fmi3FreeFMUState", C.byref(state)) == OK
    assert s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(b""), 1) == OK
    s.initialize()
    expect_error(lib, s.f("fmi3SetString", vr, 1, (C.c_char_p * 1)(b"late.xodr"), 1),
                 "path_file (Parameter, Fixed) cannot be set")
    s.free()


CASES = {name[5:]: f for name, f in list(globals().items()) if name.startswith("case_")}

LIBRARY = Library3
