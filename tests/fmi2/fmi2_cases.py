"""Hostile and careless calls on the raw C ABI, one case per function. test_fmi2_cases.py
runs each case in its own process (support/cases.py) so that a crash shows up as a failed
test. Each case asserts the status the standard asks for, the
message the importer's logger receives, and that the instance stays usable."""
import ctypes as C
import math
import re
import threading

from fmi2_raw import (CO_SIMULATION, DISCARD, ERROR, LAST_SUCCESSFUL_TIME, MODEL_EXCHANGE,
                     OK, SIGNATURES, TERMINATED, EventInfo, Instance, Library, reals,
                     vrs)
from paths import FMUS as FMUS_DIR

NULL = None


def case_null_instance_in_every_function(lib):
    """fmi2Error for a NULL component everywhere, fmi2FreeInstance(NULL) is harmless."""
    d = lib.dll
    for name, (res, args) in SIGNATURES.items():
        if not args or args[0] is not C.c_void_p or name == "fmi2Instantiate":
            continue
        zeros = [a() if isinstance(a, type) and issubclass(a, C._SimpleCData) else None
                 for a in args[1:]]
        status = getattr(d, name)(None, *zeros)
        if name == "fmi2FreeInstance":
            assert status is None
        else:
            assert status == ERROR, (name, status)
    assert d.fmi2GetTypesPlatform() == b"default" and d.fmi2GetVersion() == b"2.0"


def case_instantiate_refuses_bad_arguments(lib):
    d, guid = lib.dll, lib.md.guid.encode()
    cb = lib.callbacks()
    assert not d.fmi2Instantiate(None, CO_SIMULATION, guid, None, C.byref(cb), 0, 0)
    assert "instanceName is NULL, empty or blank" in lib.text()
    assert not d.fmi2Instantiate(b"", CO_SIMULATION, guid, None, C.byref(cb), 0, 0)
    assert not d.fmi2Instantiate(b"r", CO_SIMULATION, None, None, C.byref(cb), 0, 0)
    assert "fmuGUID is NULL" in lib.text()
    assert not d.fmi2Instantiate(b"r", CO_SIMULATION, b"{not-this-fmu}", None, C.byref(cb), 0, 0)
    assert "does not match" in lib.text()
    me = d.fmi2Instantiate(b"r", MODEL_EXCHANGE, guid, None, C.byref(cb), 0, 0)
    assert me, "Model Exchange is offered too"
    d.fmi2FreeInstance(me)
    assert not d.fmi2Instantiate(b"r", 7, guid, None, C.byref(cb), 0, 0)
    assert "fmuType = 7: must be fmi2ModelExchange (0) or fmi2CoSimulation (1)" in lib.text()
    assert not d.fmi2Instantiate(b"r", CO_SIMULATION, guid, None, None, 0, 0)
    # no logger: accepted, messages are dropped
    quiet = lib.callbacks(logger=False)
    c = d.fmi2Instantiate(b"r", CO_SIMULATION, guid, None, C.byref(quiet), 0, 0)
    assert c and d.fmi2DoStep(c, 0.0, 0.1, 1) == ERROR
    d.fmi2FreeInstance(c)
    # invalid UTF-8 in the name is refused like a missing name, not a crash
    assert not d.fmi2Instantiate(b"\xff\xfe", CO_SIMULATION, guid, None, C.byref(cb), 0, 0)
    assert all(m[2] == ERROR for m in lib.messages)


def case_null_arrays_and_lengths(lib):
    s = Instance(lib)
    s.initialize()
    out = (C.c_double * 2)()
    assert s.f("fmi2GetReal", None, 2, out) == ERROR
    assert "vr[] is NULL" in lib.text()
    assert s.f("fmi2GetReal", vrs(lib.vr["m"], lib.vr["J"]), 2, None) == ERROR
    assert s.f("fmi2SetReal", vrs(lib.vr["v_ref"]), 1, None) == ERROR
    assert s.f("fmi2GetInteger", vrs(lib.vr["path_type"]), 1, None) == ERROR
    assert s.f("fmi2SetDebugLogging", 1, 3, None) == ERROR
    # nvr = 0 with NULL arrays is a valid empty call
    for name in ("fmi2GetReal", "fmi2SetReal", "fmi2GetInteger", "fmi2SetInteger",
                 "fmi2GetBoolean", "fmi2SetBoolean", "fmi2GetString", "fmi2SetString"):
        assert s.f(name, None, 0, None) == OK, name
    for name in ("fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
                 "fmi2GetBooleanStatus", "fmi2GetStringStatus"):
        assert s.f(name, LAST_SUCCESSFUL_TIME, None) == ERROR, name
    assert s.step(0.0, 0.1) == OK, "refusals changed nothing"
    s.free()


def case_unknown_and_wrongly_typed_value_references(lib):
    s = Instance(lib)
    s.initialize()
    n = len(lib.md.modelVariables)
    d = (C.c_double * 1)()
    i = (C.c_int * 1)()
    strs = (C.c_char_p * 1)()
    assert s.f("fmi2GetReal", vrs(n), 1, d) == ERROR
    assert f"unknown value reference {n}" in lib.text()
    assert s.f("fmi2GetReal", vrs(2**32 - 1), 1, d) == ERROR
    assert s.f("fmi2GetInteger", vrs(lib.vr["x"]), 1, i) == ERROR
    assert "is Real x, not Integer" in lib.text()
    assert s.f("fmi2GetReal", vrs(lib.vr["path_type"]), 1, d) == ERROR
    m = vrs(lib.vr["m"])
    assert s.f("fmi2GetBoolean", m, 1, i) == ERROR
    assert s.f("fmi2GetString", m, 1, strs) == ERROR
    assert s.f("fmi2SetString", m, 1, strs) == ERROR
    assert s.f("fmi2SetBoolean", m, 1, i) == ERROR
    assert s.f("fmi2SetInteger", vrs(lib.vr["v_ref"]), 1, i) == ERROR
    assert s.step(0.0, 0.1) == OK
    s.free()


def case_directional_derivatives_are_exact_and_bad_calls_change_nothing(lib):
    """fmi2GetDirectionalDerivative (section 2.1.9). In Initialization Mode the start pose on
    the circle is x = R - e_y(0), y = 0: dx/dR = 1, dx/de_y(0) = -1, dy/de_y(0) = 0. After it,
    der(theta) = omega = r (phi1' - phi2') / b and v = r (phi1' + phi2') / 2 (eq. 5): their
    derivatives on phi1_dot are r / b and r / 2, as f64 computes them. Bad calls are fmi2Error
    with the reason, write nothing, and the instance goes on."""
    d = lib.dll
    v = lib.vr
    s = Instance(lib)
    out = (C.c_double * 2)(5.0, 5.0)
    assert s.f("fmi2GetDirectionalDerivative", vrs(v["x"]), 1, vrs(v["e_y_0"]), 1,
               reals(1.0), out) == ERROR
    assert "not allowed in state" in lib.text()
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 1, 20.0) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    for known, want in (("path_radius", [1.0, 0.0]), ("e_y_0", [-1.0, 0.0])):
        assert s.f("fmi2GetDirectionalDerivative", vrs(v["x"], v["y"]), 2, vrs(v[known]), 1,
                   reals(1.0), out) == OK, lib.text()
        assert list(out) == want, (known, list(out))
    assert s.f("fmi2ExitInitializationMode") == OK
    assert s.step(0.0, 0.01) == OK
    assert s.f("fmi2GetDirectionalDerivative", vrs(v["der(theta)"], v["v"]), 2,
               vrs(v["phi1_dot"]), 1, reals(1.0), out) == OK, lib.text()
    assert list(out) == [0.1 / 0.5, 0.1 / 2], list(out)
    one = vrs(v["der(theta)"])
    for args, fragment in (
        ((None, 1, vrs(v["phi1_dot"]), 1, reals(1.0)), "unknowns is NULL"),
        ((one, 1, None, 1, reals(1.0)), "knowns is NULL"),
        ((one, 1, vrs(v["phi1_dot"]), 1, None), "seed is NULL"),
        ((one, 1, vrs(2**32 - 1), 1, reals(1.0)), "unknown value reference 4294967295"),
        ((one, 1, vrs(v["m"]), 1, reals(1.0)), "m (value reference"),
        ((one, 1, vrs(v["path_type"]), 1, reals(1.0)), "is Integer, not Real"),
        ((vrs(v["k1"]), 1, vrs(v["x"]), 1, reals(1.0)), "neither an output nor a state"),
    ):
        mark = (C.c_double * 1)(5.0)
        assert s.f("fmi2GetDirectionalDerivative", *args, mark) == ERROR, fragment
        assert fragment in lib.messages[-1][4], (fragment, lib.messages[-1])
        assert mark[0] == 5.0, "a refusal writes nothing"
    assert s.f("fmi2GetDirectionalDerivative", one, 1, vrs(v["x"]), 1, reals(1.0), None) \
        == ERROR
    assert "sensitivity is NULL" in lib.text()
    assert s.step(0.01, 0.01) == OK, "the instance goes on"
    assert d.fmi2GetDirectionalDerivative(s.c, None, 0, None, 0, None, None) == OK
    s.free()


def case_non_finite_inputs_and_parameters_are_refused(lib):
    s = Instance(lib)
    for bad in (math.nan, math.inf, -math.inf):
        assert s.set(m=bad) == ERROR
    assert "m = NaN is not a finite number" in lib.text()
    s.initialize()
    before = s.get("v_ref", "k1", "u1")
    for bad in (math.nan, math.inf):
        assert s.set(v_ref=bad) == ERROR
        assert s.set(k1=bad) == ERROR
    assert s.set(v_ref=0.5, k2=math.nan) == ERROR, "the whole call is refused"
    assert s.get("v_ref", "k1", "u1") == before, "nothing was applied"
    assert s.step(0.0, 0.1) == OK
    assert all(math.isfinite(v) for v in s.get("x", "y", "theta", "tau1", "tau2"))
    s.free()


RULES = [
    ({"m": 0.0}, "m = 0 must be finite and > 0"),
    ({"m": -9.0}, "m = -9 must be finite and > 0"),
    ({"J": 0.0}, "J = 0 must be finite and > 0"),
    ({"b": -0.5}, "b = -0.5 must be finite and > 0"),
    ({"r": 0.0}, "r = 0 must be finite and > 0"),
    ({"path_radius": 0.0}, "path_radius = 0 must be finite and > 0"),
    ({"path_radius": -2.0}, "path_radius = -2 must be finite and > 0"),
    ({"k1": -2.0}, "k1 = -2 must be finite and > 0"),
    ({"k2": 0.0}, "k2 = 0 must be finite and > 0"),
    ({"gamma_rho": -1.0}, "gamma_rho = -1 must be finite and >= 0"),
    ({"k_v": -5.0}, "k_v = -5 must be finite and > 0"),
    ({"a_hat_0": 0.0}, "a_hat_0 = 0 must be finite and > 0"),
    ({"gamma_beta": -1.0}, "gamma_beta = -1 must be finite and >= 0"),
    ({"gamma_mu": -200.0}, "gamma_mu = -200 must be finite and >= 0"),
    ({"m_nom": -10.0}, "m_nom = -10 must be finite and >= 0"),
    ({"m_nom": 1e308, "r": 10.0}, "m_nom = 1e308 makes m_nom r, the speed loop's gain overflow"),
    ({"h_max": -1.0}, "h_max = -1.0 must be 0 (automatic) or finite and >= 1e-9 s"),
    ({"h_max": 1e-300}, "h_max = 1e-300 must be 0 (automatic) or finite and >= 1e-9 s"),
    ({"c": 1.0}, "must be at least m c^2"),
    ({"e_y_0": 2.0}, "1 - c_r e_y = 0 <= 0"),
    ({"e_y_0": 3.0}, "e_y_0 = 3"),
    # overflow is named as overflow, numbers in exponent notation
    ({"b": 5e-324}, "b = 5e-324 makes r / b of eq. (5) overflow"),
    ({"r": 1e308}, "r = 1e308 makes r / b of eq. (5) overflow"),
    ({"path_radius": 1e308}, "path_radius = 1e308 must be at most 1e150 (x^2 + y^2 of the "
                             "projection, eq. (17), overflows beyond"),
    ({"e_y_0": -1e300}, "e_y_0 = -1e300 makes the start pose's distance from the path"),
]


def case_nonphysical_parameters_are_refused_with_the_rule(lib):
    s = Instance(lib)
    for values, rule in RULES:
        assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
        assert s.set(**values) == OK
        assert s.f("fmi2EnterInitializationMode") == OK
        assert s.f("fmi2ExitInitializationMode") == ERROR, values
        assert rule in lib.messages[-1][4], (rule, lib.messages[-1])
        assert lib.messages[-1][4].startswith("fmi2ExitInitializationMode:")
        assert s.step(0.0, 0.1) == ERROR, "the error state allows no step"
        assert s.f("fmi2Reset") == OK
    i = (C.c_int * 1)(6)
    assert s.f("fmi2SetInteger", vrs(lib.vr["path_type"]), 1, i) == ERROR
    assert "path_type = 6 is outside [0, 5]" in lib.text()
    s.initialize()
    assert s.step(0.0, 0.1) == OK
    s.free()


def case_a_huge_circle_starts_and_follows_like_the_line(lib):
    """Radii of 1e8 and 1e10 m are legal (the start's e_y = R - |P| rounds
    at the size of R); over 10 s such a circle is the straight line to within the path's
    deviation s^2 / (2 R) and that rounding."""
    def errors(**values):
        s = Instance(lib)
        s.initialize(e_y_0=0.01, **values)
        start = s.get("e_y", "e_theta")
        end = run_to(s, 10.0, 0.1)
        s.free()
        return start, [end[OUTPUTS.index(n)] for n in ("e_y", "e_theta", "e_omega", "v")]

    i = (C.c_int * 1)(1)
    line = Instance(lib)
    assert line.f("fmi2SetInteger", vrs(lib.vr["path_type"]), 1, i) == OK
    line.initialize(e_y_0=0.01)
    line_end = run_to(line, 10.0, 0.1)
    line_end = [line_end[OUTPUTS.index(n)] for n in ("e_y", "e_theta", "e_omega", "v")]
    line.free()
    # at 1e10 m the pose's absolute coordinates keep increments to ulp(1e10) = 2e-6 m per
    # internal step: the run is that much noisier, still as close as 1e-3
    for radius, within in ((1e8, None), (1e10, 1e-3)):
        start, end = errors(path_radius=radius)
        assert abs(start[0] - 0.01) <= 4 * 2.2e-16 * radius and abs(start[1] - 0.2) < 1e-9
        deviation = 10.0 ** 2 / (2 * radius) + 8 * 2.2e-16 * radius
        bound = within or 10 * deviation + 1e-9
        assert all(abs(a - b) <= bound for a, b in zip(end, line_end)), (radius, end, line_end)


def case_tunable_parameters_are_checked_while_stepping(lib):
    s = Instance(lib)
    s.initialize()
    assert s.step(0.0, 0.5) == OK
    assert s.set(k1=-1.0) == ERROR
    assert "k1 = -1 must be finite and > 0; the values were not applied" in lib.text()
    assert s.get("k1") == [2.0]
    assert s.set(m=10.0) == ERROR and "cannot be set in state stepComplete" in lib.text()
    assert s.set(x=1.0) == ERROR
    assert s.set(k1=3.0) == OK and s.get("k1") == [3.0]
    assert s.step(0.5, 0.5) == OK
    s.free()


def case_booleans_follow_the_fmi2_rules(lib):
    """adapt_coupling: fmi2False at the start, any nonzero fmi2Boolean is fmi2True, a fixed
    parameter cannot change after initialization, a Boolean is not a Real, NULL arrays are
    refused; with the coupling law on, its estimates move."""
    s = Instance(lib)
    adapt = vrs(lib.vr["adapt_coupling"])
    b = (C.c_int * 1)(5)
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    assert s.f("fmi2GetBoolean", adapt, 1, b) == OK and b[0] == 0
    assert s.f("fmi2SetBoolean", adapt, 1, (C.c_int * 1)(-7)) == OK
    assert s.f("fmi2GetBoolean", adapt, 1, b) == OK and b[0] == 1, "nonzero is fmi2True"
    assert s.f("fmi2SetBoolean", adapt, 1, None) == ERROR and "value[] is NULL" in lib.text()
    assert s.f("fmi2GetBoolean", None, 1, b) == ERROR and "vr[] is NULL" in lib.text()
    assert s.f("fmi2SetReal", adapt, 1, reals(1.0)) == ERROR
    assert "is Boolean adapt_coupling, not Real" in lib.text()
    assert s.f("fmi2GetInteger", adapt, 1, b) == ERROR
    assert s.set(c=0.1) == OK
    assert s.f("fmi2ExitInitializationMode") == OK, lib.text()
    assert s.f("fmi2SetBoolean", adapt, 1, (C.c_int * 1)(0)) == ERROR
    assert "cannot be set in state stepComplete" in lib.text()
    assert s.step(0.0, 0.5) == OK
    beta_hat, mu_hat = s.get("beta_hat", "mu_hat")
    assert beta_hat != 0.0 and mu_hat != 0.0
    assert s.f("fmi2GetBoolean", adapt, 1, b) == OK and b[0] == 1
    s.free()


def case_do_step_arguments(lib):
    s = Instance(lib)
    s.initialize(stop=1.0)
    for h in (0.0, -0.1, math.nan, math.inf):
        assert s.step(0.0, h) == ERROR, h
    assert "communicationStepSize = 0 must be finite and > 0" in lib.text()
    assert s.step(0.5, 0.1) == ERROR
    assert "currentCommunicationPoint = 0.5 but the FMU is at t = 0" in lib.text()
    assert s.step(math.nan, 0.1) == ERROR
    t = 0.0
    for _ in range(10):  # importers accumulate t += h
        assert s.step(t, 0.1) == OK
        t += 0.1
    assert t != 1.0  # 0.9999999999999999
    assert s.step(t, 0.1) == ERROR and "passes the stop time 1" in lib.text()
    out = (C.c_double * 1)()
    assert s.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, out) == OK
    assert abs(out[0] - 1.0) < 1e-12
    assert s.f("fmi2Terminate") == OK
    assert s.step(t, 0.1) == ERROR and "state terminated" in lib.text()
    assert s.f("fmi2Reset") == OK
    s.free()


def aim_at_the_centre(s):
    """A heavy robot on a straight course through the circle's centre at t = 0.5 s."""
    s.initialize(J=1e6, k1=1e-9, e_y_0=1.5, e_theta_0=math.pi / 2, e_omega_0=1.5)


def case_singularity_during_a_step_is_a_discard_with_a_valid_state(lib):
    s = Instance(lib, logging_on=1)  # fmi2Discard messages are debug messages (section 2.1.3)
    aim_at_the_centre(s)
    saved = C.c_void_p()
    assert s.f("fmi2GetFMUstate", C.byref(saved)) == OK
    assert s.step(0.0, 1.0) == DISCARD
    assert lib.messages[-1][2:4] == (DISCARD, "logStatusDiscard")
    assert "1 - c_r e_y" in lib.text() and "fmi2LastSuccessfulTime" in lib.text()
    t = (C.c_double * 1)()
    assert s.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, t) == OK
    assert 0.45 < t[0] <= 0.5, t[0]
    values = s.get("x", "y", "theta", "e_y", "e_theta", "u2", "tau1", "a_hat")
    assert all(math.isfinite(v) for v in values), values
    assert 0.0 <= values[0] < 0.06, "stopped just before the centre"
    terminated = (C.c_int * 1)()
    assert s.f("fmi2GetBooleanStatus", TERMINATED, terminated) == OK and terminated[0] == 1
    assert s.step(t[0], 0.1) == ERROR and "state stepFailed" in lib.text()
    # a saved state from before the Discard brings the instance back
    assert s.f("fmi2SetFMUstate", saved) == OK
    assert s.step(0.0, 0.25) == OK
    assert s.f("fmi2FreeFMUstate", C.byref(saved)) == OK and not saved.value
    s.free()
    s = Instance(lib)
    aim_at_the_centre(s)
    assert s.step(0.0, 1.0) == DISCARD
    assert s.f("fmi2Terminate") == OK
    s.free()


def case_overflow_during_a_step_is_a_discard_not_nan(lib):
    s = Instance(lib, logging_on=1)
    s.initialize()
    assert s.step(0.0, 0.5) == OK
    assert s.set(v_ref=1e300) == OK
    assert s.step(0.5, 0.5) == DISCARD
    assert "no longer finite" in lib.messages[-1][4]
    t = (C.c_double * 1)()
    assert s.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, t) == OK and 0.5 <= t[0] < 1.0
    assert all(math.isfinite(v) for v in s.get(*OUTPUTS)), s.get(*OUTPUTS)
    s.free()


def case_a_step_too_long_for_h_max_is_a_quick_discard(lib):
    s = Instance(lib, logging_on=1)
    s.initialize(h_max=1e-9)
    before = s.get(*OUTPUTS)
    assert s.step(0.0, 1e3) == DISCARD
    assert "more than 10000000" in lib.messages[-1][4]
    t = (C.c_double * 1)()
    assert s.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, t) == OK and t[0] == 0.0
    assert s.get(*OUTPUTS) == before
    # shorter steps would do: fmi2Terminated is false, so a master retries (section 4.2.3)
    terminated = (C.c_int * 1)(7)
    assert s.f("fmi2GetBooleanStatus", TERMINATED, terminated) == OK and terminated[0] == 0
    s.free()
    s = Instance(lib)
    s.initialize()
    assert s.step(0.0, 1e300) == DISCARD, "no endless loop for a huge step"
    s.free()


def case_fmu_state_pointers_and_buffers(lib):
    s = Instance(lib)
    s.initialize()
    assert s.f("fmi2SetFMUstate", None) == ERROR and "FMUstate is NULL" in lib.text()
    assert s.f("fmi2GetFMUstate", None) == ERROR
    assert s.f("fmi2FreeFMUstate", None) == ERROR
    empty = C.c_void_p()
    assert s.f("fmi2FreeFMUstate", C.byref(empty)) == OK, "freeing NULL is a no-op"
    size = C.c_size_t()
    assert s.f("fmi2SerializedFMUstateSize", None, C.byref(size)) == ERROR
    state = C.c_void_p()
    assert s.f("fmi2GetFMUstate", C.byref(state)) == OK
    assert s.f("fmi2SerializedFMUstateSize", state, None) == ERROR
    assert s.f("fmi2SerializedFMUstateSize", state, C.byref(size)) == OK and size.value > 28
    small = C.create_string_buffer(size.value - 1)
    assert s.f("fmi2SerializeFMUstate", state, small, size.value - 1) == ERROR
    assert "the state needs" in lib.text()
    buf = C.create_string_buffer(size.value)
    assert s.f("fmi2SerializeFMUstate", state, None, size.value) == ERROR
    assert s.f("fmi2SerializeFMUstate", state, buf, size.value) == OK
    raw = buf.raw
    out = C.c_void_p()
    for bad, why in ((raw[:-1], "truncated"), (raw[:5], "header"), (b"\x00" * len(raw), "header"),
                     (raw[:40] + bytes([raw[40] ^ 1]) + raw[41:], "checksum")):
        assert s.f("fmi2DeSerializeFMUstate", bad, len(bad), C.byref(out)) == ERROR
        assert why in lib.messages[-1][4], (why, lib.messages[-1])
        assert not out.value
    foreign = raw.replace(lib.md.guid.encode()[:8], b"{0000000")
    assert s.f("fmi2DeSerializeFMUstate", foreign, len(foreign), C.byref(out)) == ERROR
    assert s.f("fmi2DeSerializeFMUstate", raw, len(raw), None) == ERROR
    assert s.f("fmi2DeSerializeFMUstate", None, 10, C.byref(out)) == ERROR
    assert s.f("fmi2DeSerializeFMUstate", raw, len(raw), C.byref(out)) == OK and out.value
    # a second deserialization into the same FMUstate overwrites it in place
    again = C.c_void_p(out.value)
    assert s.f("fmi2DeSerializeFMUstate", raw, len(raw), C.byref(again)) == OK
    assert again.value == out.value
    for st in (state, out):
        assert s.f("fmi2FreeFMUstate", C.byref(st)) == OK and not st.value
    assert s.step(0.0, 0.1) == OK
    s.free()


def run_to(s, t_end, h, t=0.0):
    """Steps from t to t_end like an importer (t += h); returns every output there."""
    while t < t_end - 1e-12:
        assert s.step(t, h) == OK
        t += h
    return s.get(*OUTPUTS)


OUTPUTS = ["x", "y", "theta", "v", "omega", "e_y", "e_theta", "e_omega", "omega_d", "u1",
           "u2", "tau1", "tau2", "rho_hat", "a_hat", "s"]


def case_rollback_and_restore_into_a_fresh_instance_continue_bit_identically(lib):
    a = Instance(lib)
    a.initialize()
    run_to(a, 1.0, 0.01)
    state, raw = a.save()
    first = run_to(a, 1.5, 0.01, t=1.0)
    # rollback
    assert a.f("fmi2SetFMUstate", state) == OK
    assert run_to(a, 1.5, 0.01, t=1.0) == first
    # restore into a fresh instance (still in the instantiated state)
    b = Instance(lib, name=b"fresh")
    restored = C.c_void_p()
    assert b.f("fmi2DeSerializeFMUstate", raw, len(raw), C.byref(restored)) == OK
    assert b.f("fmi2SetFMUstate", restored) == OK
    assert run_to(b, 1.5, 0.01, t=1.0) == first
    for inst, st in ((a, state), (b, restored)):
        assert inst.f("fmi2FreeFMUstate", C.byref(st)) == OK
        inst.free()


def case_error_state_is_left_by_a_saved_state(lib):
    s = Instance(lib)
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    saved = C.c_void_p()
    assert s.f("fmi2GetFMUstate", C.byref(saved)) == OK
    assert s.set(e_y_0=2.5) == OK
    assert s.f("fmi2ExitInitializationMode") == ERROR
    assert s.set(e_y_0=0.5) == ERROR and "state error" in lib.text()
    assert s.get("e_y_0") == [2.5], "getters answer in the error state"
    assert s.f("fmi2SetFMUstate", saved) == OK
    assert s.get("e_y_0") == [0.5]
    assert s.f("fmi2ExitInitializationMode") == OK
    assert s.step(0.0, 0.1) == OK
    assert s.f("fmi2FreeFMUstate", C.byref(saved)) == OK
    s.free()


def case_reset_restores_every_start_value(lib):
    s = Instance(lib)
    start = {v.name: float(v.start) for v in lib.md.modelVariables
             if v.start is not None and v.type == "Real"}
    s.initialize(**{n: v * 1.1 + 0.01 for n, v in start.items() if n not in ("c",)})
    assert s.step(0.0, 0.1) in (OK, DISCARD)
    assert s.f("fmi2Reset") == OK
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    for name, value in start.items():
        assert s.get(name) == [value], name
    i = (C.c_int * 1)()
    assert s.f("fmi2GetInteger", vrs(lib.vr["path_type"]), 1, i) == OK and i[0] == 0
    e_y, e_theta = s.get("e_y", "e_theta")
    assert e_y == 0.5 and abs(e_theta - 0.2) < 1e-15
    s.free()


def case_debug_logging_honours_categories(lib):
    s = Instance(lib, logging_on=0)
    cats = (C.c_char_p * 2)(b"logEvents", b"noSuchCategory")
    assert s.f("fmi2SetDebugLogging", 1, 2, cats) == ERROR
    assert 'unknown log category "noSuchCategory"' in lib.text()
    assert s.f("fmi2SetDebugLogging", 1, 1, (C.c_char_p * 1)(None)) == ERROR
    n = len(lib.messages)
    s.initialize()
    assert len(lib.messages) == n, "logging off: no event messages"
    assert s.f("fmi2SetDebugLogging", 1, 1, (C.c_char_p * 1)(b"logEvents")) == OK
    state = C.c_void_p()
    assert s.f("fmi2GetFMUstate", C.byref(state)) == OK
    assert lib.messages[-1][3] == "logEvents" and lib.messages[-1][2] == OK
    assert s.f("fmi2SetDebugLogging", 0, 0, None) == OK
    n = len(lib.messages)
    assert s.f("fmi2SetFMUstate", state) == OK
    assert len(lib.messages) == n, "all categories off"
    assert s.step(0.5, 0.1) == ERROR and len(lib.messages) == n + 1, "errors always logged"
    assert lib.messages[-1][3] == "logStatusError"
    assert s.f("fmi2FreeFMUstate", C.byref(state)) == OK
    s.free()


def case_messages_name_the_instance_and_escape_percent_signs(lib):
    cb = lib.callbacks(env=0xBEEF)
    name = C.create_string_buffer(b"robot %s %n")
    c = lib.dll.fmi2Instantiate(name, CO_SIMULATION, lib.md.guid.encode(), None,
                                C.byref(cb), 0, 0)
    name.value = b"overwritten"
    assert lib.dll.fmi2DoStep(c, 0.0, 0.1, 1) == ERROR
    env, inst, status, category, message = lib.messages[-1]
    assert env == 0xBEEF and inst == b"robot %s %n"
    assert message == "fmi2DoStep: not allowed in state instantiated (illegal call sequence)"
    lib.dll.fmi2FreeInstance(c)


def calling_sequence_tables():
    """The glue's FMI 2.0 calling-sequence tables, as build-fmu writes them from its masks
    (target/fmu/calling-sequence.json): [Co-Simulation, Model Exchange], each
    {function: set of states}."""
    import json
    path = FMUS_DIR / "calling-sequence.json"
    tables = json.loads(path.read_text())["fmi2"]
    return [{f: set(states) for f, states in tables[i]["functions"].items()}
            for i in ("CoSimulation", "ModelExchange")]


def drive_to(lib, state, kind=CO_SIMULATION):
    """A fresh instance of `kind` in the given state (of that interface's state machine)."""
    s = Instance(lib, kind=kind)
    if state == "instantiated":
        return s
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
    if state == "error":
        assert s.set(m=-1.0) == OK
    if state == "stepFailed":
        assert s.set(J=1e6, k1=1e-9, e_y_0=1.5, e_theta_0=math.pi / 2, e_omega_0=1.5) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    if state == "initializationMode":
        return s
    if state == "error":
        assert s.f("fmi2ExitInitializationMode") == ERROR
        return s
    assert s.f("fmi2ExitInitializationMode") == OK
    if state == "stepFailed":
        assert s.step(0.0, 1.0) == DISCARD
    if kind == MODEL_EXCHANGE and state != "eventMode":
        s.to_continuous_time_mode()
    if state == "terminated":
        assert s.f("fmi2Terminate") == OK
    return s


def valid_call(s, name):
    """Calls `name` with valid arguments; returns the status."""
    lib = s.lib
    d = (C.c_double * 1)()
    i = (C.c_int * 1)()
    st = C.c_void_p()
    if name == "fmi2SetDebugLogging":
        return s.f(name, 0, 0, None)
    if name in ("fmi2SetupExperiment",):
        return s.f(name, 0, 0.0, 0.0, 0, 0.0)
    if name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                "fmi2Reset", "fmi2CancelStep"):
        return s.f(name)
    if name == "fmi2GetReal":
        return s.f(name, vrs(lib.vr["x"]), 1, d)
    if name == "fmi2GetInteger":
        return s.f(name, vrs(lib.vr["path_type"]), 1, i)
    if name in ("fmi2GetBoolean", "fmi2GetString", "fmi2SetBoolean", "fmi2SetString"):
        return s.f(name, None, 0, None)
    if name == "fmi2SetReal":
        return s.f(name, vrs(lib.vr["v_ref"]), 1, reals(1.0))
    if name == "fmi2SetInteger":
        return s.f(name, None, 0, None)
    if name == "fmi2GetFMUstate":
        status = s.f(name, C.byref(st))
        if st.value:
            s.f("fmi2FreeFMUstate", C.byref(st))
        return status
    if name in ("fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize",
                "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate"):
        return None  # need a saved state: covered by the FMU-state cases
    if name == "fmi2GetDirectionalDerivative":
        return s.f(name, None, 0, None, 0, None, None)
    if name in ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives"):
        return s.f(name, None, 0, None, None)
    if name == "fmi2DoStep":
        t = (C.c_double * 1)()
        s.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, t)
        return s.f(name, t[0], 0.01, 1)
    if name == "fmi2GetRealStatus":
        return s.f(name, LAST_SUCCESSFUL_TIME, d)
    if name == "fmi2GetBooleanStatus":
        return s.f(name, TERMINATED, i)
    if name in ("fmi2EnterEventMode", "fmi2EnterContinuousTimeMode"):
        return s.f(name)
    if name == "fmi2NewDiscreteStates":
        return s.f(name, C.byref(EventInfo()))
    if name == "fmi2CompletedIntegratorStep":
        return s.f(name, 1, C.byref(C.c_int()), C.byref(C.c_int()))
    if name == "fmi2SetTime":
        return s.f(name, 0.0)
    if name == "fmi2SetContinuousStates":
        x = (C.c_double * lib.nx)()
        if s.f("fmi2GetContinuousStates", x, lib.nx) != OK:
            x = (C.c_double * lib.nx)(*[1.0] * lib.nx)
        return s.f(name, x, lib.nx)
    if name in ("fmi2GetDerivatives", "fmi2GetContinuousStates",
                "fmi2GetNominalsOfContinuousStates"):
        return s.f(name, (C.c_double * lib.nx)(), lib.nx)
    if name == "fmi2GetEventIndicators":
        return s.f(name, (C.c_double * max(lib.nz, 1))(), lib.nz)
    if name in ("fmi2GetStatus", "fmi2GetIntegerStatus", "fmi2GetStringStatus"):
        return s.f(name, 0, C.cast(C.pointer(i), C.POINTER(C.c_int)) if name != "fmi2GetStringStatus" else (C.c_char_p * 1)())
    raise AssertionError(name)


def case_every_function_in_every_state_follows_the_table(lib):
    table = calling_sequence_tables()[0]
    assert len(table) == 31
    for state in ("instantiated", "initializationMode", "stepComplete", "stepFailed",
                  "terminated", "error"):
        for name, allowed in table.items():
            if name == "fmi2FreeInstance":
                continue
            s = drive_to(lib, state)
            n = len(lib.messages)
            status = valid_call(s, name)
            if status is None:
                s.free()
                continue
            refused = any("illegal call sequence" in (m[4] or "") for m in lib.messages[n:])
            if state in allowed:
                assert not refused, (name, state, lib.messages[n:])
            else:
                assert refused and status == ERROR, (name, state, status)
                assert re.search(rf"^{name}: not allowed in state {state}", lib.messages[-1][4])
            s.free()


def case_every_model_exchange_function_in_every_state_follows_the_table(lib):
    """Section 3.2.3's table, as the glue's masks give it; Co-Simulation functions are refused on a Model
    Exchange instance in every state."""
    table = calling_sequence_tables()[1]
    assert len(table) == 32
    co_simulation_only = set(calling_sequence_tables()[0]) - set(table)
    assert "fmi2DoStep" in co_simulation_only and len(co_simulation_only) == 9
    for state in ("instantiated", "initializationMode", "eventMode", "continuousTimeMode",
                  "terminated", "error"):
        for name, allowed in [*table.items(), *((n, set()) for n in co_simulation_only)]:
            if name == "fmi2FreeInstance":
                continue
            s = drive_to(lib, state, kind=MODEL_EXCHANGE)
            n = len(lib.messages)
            status = valid_call(s, name)
            if status is None:
                s.free()
                continue
            texts = [m[4] or "" for m in lib.messages[n:]]
            refused = any("illegal call sequence" in t or "CoSimulation function" in t
                          for t in texts)
            if state in allowed:
                assert not refused, (name, state, texts)
            else:
                assert refused and status == ERROR, (name, state, status, texts)
            s.free()
    # and the Model Exchange functions on a Co-Simulation instance
    s = drive_to(lib, "stepComplete")
    for name in set(table) - set(calling_sequence_tables()[0]):
        assert valid_call(s, name) == ERROR, name
        assert "a ModelExchange function" in lib.messages[-1][4], (name, lib.messages[-1])
    assert s.step(0.0, 0.01) == OK
    s.free()


def case_model_exchange_refuses_null_arrays_wrong_sizes_and_non_finite_states(lib):
    s = Instance(lib, kind=MODEL_EXCHANGE)
    s.initialize()
    assert s.f("fmi2NewDiscreteStates", None) == ERROR
    assert "fmi2EventInfo* is NULL" in lib.text()
    s.to_continuous_time_mode()
    nx, nz = lib.nx, lib.nz
    x0 = s.vector("fmi2GetContinuousStates", nx)
    for name in ("fmi2GetContinuousStates", "fmi2GetDerivatives", "fmi2SetContinuousStates",
                 "fmi2GetNominalsOfContinuousStates"):
        assert s.f(name, None, nx) == ERROR, name
        assert s.f(name, (C.c_double * (nx + 1))(), nx + 1) == ERROR, name
        assert f"nx = {nx + 1}, this FMU has {nx} continuous states" in lib.messages[-1][4]
    assert s.f("fmi2GetEventIndicators", (C.c_double * (nz + 1))(), nz + 1) == ERROR
    # n = 0 with a non-NULL pointer is how fmpy asks for no event indicators
    assert s.f("fmi2GetEventIndicators", (C.c_double * 1)(), 0) == (OK if nz == 0 else ERROR)
    for bad in (math.nan, math.inf, -math.inf):
        x = (C.c_double * nx)(*x0)
        x[nx - 1] = bad
        assert s.f("fmi2SetContinuousStates", x, nx) == ERROR
        assert f"x[{nx - 1}] = " in lib.messages[-1][4] and "not a finite number" in lib.messages[-1][4]
    assert s.f("fmi2SetTime", math.nan) == ERROR
    assert s.f("fmi2CompletedIntegratorStep", 1, None, None) == ERROR
    assert s.f("fmi2DoStep", 0.0, 0.1, 1) == ERROR
    assert "a CoSimulation function" in lib.messages[-1][4]
    assert s.vector("fmi2GetContinuousStates", nx) == x0, "every refusal changed nothing"
    dx = s.vector("fmi2GetDerivatives", nx)
    assert all(math.isfinite(v) for v in dx) and any(v != 0 for v in dx)
    # no stop time defined here: any finite time (the stop time's limit is a generic case)
    assert s.f("fmi2SetTime", 1e9) == OK
    assert s.f("fmi2EnterEventMode") == OK and s.f("fmi2Terminate") == OK
    s.free()


def case_continuous_states_are_set_by_value_reference_in_continuous_time_mode(lib):
    """FMI 2.0.5 section 3.2.3, fmi2SetReal condition 5: in continuousTimeMode a
    continuous-time state is set by its value reference, and the state vector and the
    derivatives follow as after fmi2SetContinuousStates of the same vector; in eventMode
    (not an input) and in Co-Simulation (an output there) it is refused."""
    states = [d.variable.derivative for d in lib.md.derivatives]
    s = Instance(lib, kind=MODEL_EXCHANGE)
    s.initialize()
    assert s.f("fmi2SetReal", vrs(states[0].valueReference), 1, reals(0.5)) == ERROR
    assert "cannot be set in state eventMode" in lib.messages[-1][4], lib.messages[-1]
    s.to_continuous_time_mode()
    x0 = s.vector("fmi2GetContinuousStates", lib.nx)
    for k, var in enumerate(states):
        x = list(x0)
        x[k] += 1e-3 * (k + 1)
        assert s.f("fmi2SetReal", vrs(var.valueReference), 1, reals(x[k])) == OK, lib.text()
        assert s.vector("fmi2GetContinuousStates", lib.nx) == x, var.name
        by_reference = s.vector("fmi2GetDerivatives", lib.nx)
        assert s.f("fmi2SetContinuousStates", (C.c_double * lib.nx)(*x), lib.nx) == OK
        assert s.vector("fmi2GetDerivatives", lib.nx) == by_reference, var.name
        assert s.f("fmi2SetContinuousStates", (C.c_double * lib.nx)(*x0), lib.nx) == OK
    assert s.f("fmi2SetReal", vrs(states[0].valueReference), 1, reals(math.nan)) == ERROR
    assert s.vector("fmi2GetContinuousStates", lib.nx) == x0, "a refused value changed nothing"
    s.free()
    cs = Instance(lib)
    cs.initialize()
    assert cs.f("fmi2SetReal", vrs(states[0].valueReference), 1, reals(0.5)) == ERROR
    assert "cannot be set in state stepComplete" in lib.messages[-1][4], lib.messages[-1]
    cs.free()


def case_many_instances_stepped_from_threads_never_affect_each_other(lib):
    ref = Instance(lib, name=b"reference")
    ref.initialize()
    expected = run_to(ref, 2.0, 0.01)
    ref.free()
    instances = [Instance(lib, name=f"robot{k}".encode()) for k in range(8)]
    for k, s in enumerate(instances):
        # odd instances run another scenario in between: they must not leak into the others
        s.initialize(**({"e_y_0": -0.7, "k1": 3.0} if k % 2 else {}))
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
    assert results[1] == results[3] == results[5] == results[7] != expected
    for s in instances:
        s.free()


def case_strings_are_copied_checked_and_stay_valid_until_the_next_get(lib):
    """fmi2SetString copies (the importer's buffer may be overwritten and freed at once);
    what fmi2GetString returns stays valid across other calls until the next GetString;
    NULL and invalid UTF-8 are refused by index; a megabyte string is kept whole; the
    fixed path_file cannot be set once initialized; FMU states carry the string."""
    s = Instance(lib)
    vr = vrs(lib.vr["path_file"])
    out = (C.c_char_p * 1)()
    # Get is allowed from initialization mode on (section 2.1.6's table), Set before
    assert s.f("fmi2GetString", vr, 1, out) == ERROR
    assert s.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
    assert s.f("fmi2EnterInitializationMode") == OK
    assert s.f("fmi2GetString", vr, 1, out) == OK and out[0] == b"", "the start value"
    given = C.create_string_buffer(b"road.xodr")
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(C.addressof(given))) == OK
    C.memset(given, ord("x"), 9)
    del given
    assert s.f("fmi2GetString", vr, 1, out) == OK and out[0] == b"road.xodr"
    pointer = C.cast(out, C.POINTER(C.c_void_p))[0]
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(b"other.csv")) == OK
    assert s.set(v_ref=1.0) == OK
    assert C.string_at(pointer) == b"road.xodr", "valid until the next fmi2GetString"
    n = len(lib.messages)
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(None)) == ERROR
    assert "value[0] is NULL" in lib.text()
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(b"\xff\xfe.xodr")) == ERROR
    assert "value[0] is not UTF-8" in lib.text()
    assert all(m[2] == ERROR for m in lib.messages[n:])
    assert s.f("fmi2GetString", vr, 1, out) == OK and out[0] == b"other.csv", "unchanged"
    big = b"d/" * (2**19) + b"road.xodr"
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(big)) == OK
    assert s.f("fmi2GetString", vr, 1, out) == OK and out[0] == big
    state, saved = s.save()
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(b"later.xodr")) == OK
    assert s.f("fmi2SetFMUstate", state) == OK
    assert s.f("fmi2GetString", vr, 1, out) == OK and out[0] == big, "the state's string"
    assert s.f("fmi2FreeFMUstate", C.byref(C.c_void_p(state.value))) == OK
    fresh = Instance(lib)
    copy = C.c_void_p()
    assert fresh.f("fmi2DeSerializeFMUstate", saved, len(saved), C.byref(copy)) == OK
    assert fresh.f("fmi2SetFMUstate", copy) == OK
    assert fresh.f("fmi2GetString", vr, 1, out) == OK and out[0] == big, "deserialized"
    fresh.free()
    s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(b""))
    assert s.f("fmi2ExitInitializationMode") == OK, lib.text()
    assert s.f("fmi2SetString", vr, 1, (C.c_char_p * 1)(b"late.xodr")) == ERROR
    assert "path_file (Parameter, Fixed) cannot be set in state stepComplete" in lib.text()
    assert s.step(0.0, 0.1) == OK
    s.free()


CASES = {name[5:]: f for name, f in list(globals().items()) if name.startswith("case_")}

LIBRARY = Library
