"""Hostile calls that apply to any of the three FMUs, driven from its model description:
each a case of CASES, which test_fmi2_cases.py runs in its own process for every FMU."""
import ctypes as C
import math

from fmi2_raw import (DISCARD, ERROR, LAST_SUCCESSFUL_TIME, MODEL_EXCHANGE, OK, SIGNATURES,
                     Instance, Library, vrs)


def outputs_of(lib):
    return [v.name for v in lib.md.modelVariables if v.causality == "output"]


def run(lib):
    d = lib.dll
    # a NULL component everywhere
    for name, (res, args) in SIGNATURES.items():
        if args and args[0] is C.c_void_p and name != "fmi2Instantiate":
            zeros = [a() if isinstance(a, type) and issubclass(a, C._SimpleCData) else None
                     for a in args[1:]]
            status = getattr(d, name)(None, *zeros)
            assert status in (None, ERROR), (name, status)
    # refusals that change nothing, then a normal run
    s = Instance(lib)
    assert s.step(0.0, 0.1) == ERROR
    first_input = next(v.name for v in lib.md.modelVariables if v.causality == "input")
    assert s.set(**{first_input: math.nan}) == ERROR
    s.initialize()
    n = len(lib.md.modelVariables)
    out = (C.c_double * 1)()
    assert s.f("fmi2GetReal", vrs(n), 1, out) == ERROR
    assert s.f("fmi2GetReal", None, 1, out) == ERROR
    assert s.set(**{outputs_of(lib)[0]: 1.0}) == ERROR
    t = 0.0
    for _ in range(50):
        assert s.step(t, 0.01) == OK, lib.text()
        t += 0.01
    # FMU state: serialize, refuse corruption, restore into a fresh instance bit-identically
    state, raw = s.save()
    bad = C.c_void_p()
    for corrupt in (raw[:-1], raw[:20] + bytes([raw[20] ^ 1]) + raw[21:]):
        assert s.f("fmi2DeSerializeFMUstate", corrupt, len(corrupt), C.byref(bad)) == ERROR
    names = outputs_of(lib)
    for _ in range(20):
        assert s.step(t, 0.01) == OK
        t += 0.01
    expected = s.get(*names)
    fresh = Instance(lib, name=b"fresh")
    restored = C.c_void_p()
    assert fresh.f("fmi2DeSerializeFMUstate", raw, len(raw), C.byref(restored)) == OK
    assert fresh.f("fmi2SetFMUstate", restored) == OK
    t2 = 0.5
    for _ in range(20):
        assert fresh.step(t2, 0.01) == OK
        t2 += 0.01
    assert fresh.get(*names) == expected
    # a huge step ends quickly (Discard for the integrating FMUs; the digital controller
    # takes it) and leaves no NaN behind
    assert fresh.step(t2, 1e300) in (OK, DISCARD)
    assert not any(math.isnan(x) for x in fresh.get(*names))
    last = (C.c_double * 1)()
    assert fresh.f("fmi2GetRealStatus", LAST_SUCCESSFUL_TIME, last) == OK
    for inst, st in ((s, state), (fresh, restored)):
        assert inst.f("fmi2FreeFMUstate", C.byref(st)) == OK
        inst.free()


def run_model_exchange(lib):
    """The Model Exchange interface driven as an importer's solver does (classical RK4
    through fmi2SetContinuousStates/fmi2GetDerivatives, steps of 0.01 s) follows the same
    FMU's co-simulation to 1e-6, and refuses what it must on the way."""
    nx, h, n = lib.nx, 0.01, 50
    states = [d.variable.derivative.name for d in lib.md.derivatives]
    cs = Instance(lib, name=b"cs")
    cs.initialize()
    for k in range(n):
        assert cs.step(k * h, h) == OK, lib.text()
    expected = cs.get(*states)
    cs.free()

    s = Instance(lib, name=b"me", kind=MODEL_EXCHANGE)
    assert s.step(0.0, h) == ERROR and "a CoSimulation function" in lib.messages[-1][4]
    assert s.vector("fmi2GetNominalsOfContinuousStates", nx) == [1.0] * nx
    s.initialize()
    s.to_continuous_time_mode()

    def rate(t, x):
        assert s.f("fmi2SetTime", t) == OK
        assert s.f("fmi2SetContinuousStates", (C.c_double * nx)(*x), nx) == OK
        return s.vector("fmi2GetDerivatives", nx)

    x = s.vector("fmi2GetContinuousStates", nx)
    # <Derivatives> declares which variable each slot of the state vector is
    assert x == s.get(*states), "the state vector in the declared order"
    rates = [d.variable.name for d in lib.md.derivatives]
    assert s.vector("fmi2GetDerivatives", nx) == s.get(*rates)
    for k in range(n):
        t = k * h
        k1 = rate(t, x)
        k2 = rate(t + h / 2, [a + h / 2 * b for a, b in zip(x, k1)])
        k3 = rate(t + h / 2, [a + h / 2 * b for a, b in zip(x, k2)])
        k4 = rate(t + h, [a + h * b for a, b in zip(x, k3)])
        x = [a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4)]
        rate(t + h, x)
        done, stop = C.c_int(), C.c_int()
        assert s.f("fmi2CompletedIntegratorStep", 1, C.byref(done), C.byref(stop)) == OK
        assert not done.value and not stop.value
    got = s.get(*states)
    for name, a, b in zip(states, got, expected):
        assert abs(a - b) <= 1e-6 * (1 + abs(b)), (name, a, b)
    bad = (C.c_double * nx)(*[math.nan] * nx)
    assert s.f("fmi2SetContinuousStates", bad, nx) == ERROR
    assert s.get(*states) == got, "the refused states were not applied"
    assert s.f("fmi2EnterEventMode") == OK and s.f("fmi2Terminate") == OK
    s.free()


def model_exchange_computes_nothing_past_the_stop_time(lib):
    """FMI 2.0.5 section 2.1.6: "If the environment tries to compute past stopTime the FMU
    has to return fmi2Error". With stopTime = 1 (from 0), fmi2SetTime(1.5) is refused, names
    both times and changes nothing, and the instance goes on; a solver's look-ahead up to
    1/50 of the run past the stop (fmpy's CVode, whose steps are at most that long) is
    allowed; without a defined stop time (fmuCheck's and fmusim's Model Exchange) any
    finite time is."""
    nx = lib.nx
    s = Instance(lib, name=b"me", kind=MODEL_EXCHANGE)
    s.initialize(stop=1.0)
    s.to_continuous_time_mode()
    assert s.f("fmi2SetTime", 1.0) == OK
    assert s.f("fmi2SetTime", 1.0 + 0.99 / 50) == OK, lib.text()
    x, dx = s.vector("fmi2GetContinuousStates", nx), s.vector("fmi2GetDerivatives", nx)
    assert s.f("fmi2SetTime", 1.5) == ERROR
    message = lib.messages[-1][4]
    assert "fmi2SetTime: time = 1.5 is past the stop time 1 of the experiment" in message, message
    assert "the time stays 1.0198" in message, message
    assert s.f("fmi2SetTime", 1.0 + 1.01 / 50) == ERROR
    assert s.vector("fmi2GetContinuousStates", nx) == x and s.vector("fmi2GetDerivatives", nx) == dx
    assert s.f("fmi2SetTime", 1.0) == OK, "the instance goes on"
    done, stop = C.c_int(), C.c_int()
    assert s.f("fmi2CompletedIntegratorStep", 1, C.byref(done), C.byref(stop)) == OK
    assert s.f("fmi2Terminate") == OK
    s.free()
    free = Instance(lib, name=b"free", kind=MODEL_EXCHANGE)
    free.initialize()
    free.to_continuous_time_mode()
    assert free.f("fmi2SetTime", 1e9) == OK, "no stop time defined: no limit"
    assert free.f("fmi2Terminate") == OK
    free.free()


CASES = {"co_simulation": run, "model_exchange": run_model_exchange,
         "model_exchange_computes_nothing_past_the_stop_time":
             model_exchange_computes_nothing_past_the_stop_time}
LIBRARY = Library
