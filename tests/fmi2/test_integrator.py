"""The integrators of a co-simulation step, on the built FMUs: the adaptive
Dormand-Prince 5(4) (`solver` = 1, the default) against step-ending scipy references, the
tolerance it takes from fmi2SetupExperiment or the DefaultExperiment, steps that end on every
communication point, bit-identical rollback with the carried step size, and variable
communication steps."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import fmi2LastSuccessfulTime
from scipy.integrate import solve_ivp

import reference
from fmi_helpers import Slave

from paths import ROOT
PLANT = str(ROOT / "target" / "fmu" / "DiffDrivePlant.fmu")
ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")


def deviation(res, ref):
    return max(np.max(np.abs(res[n] - ref[n])) for n in ERRORS)


def run(fmu_path, step, **kw):
    return simulate_fmu(fmu_path, stop_time=20.0, step_size=step, output_interval=step,
                        output=list(ERRORS), **kw)


def test_the_default_experiment_declares_the_tolerance_the_fmus_work_to(fmu_path):
    for name in ("DiffDriveRobot", "DiffDrivePlant"):
        md = read_model_description(str(ROOT / "target" / "fmu" / f"{name}.fmu"))
        assert float(md.defaultExperiment.tolerance) == 1e-10
        solver = next(v for v in md.modelVariables if v.name == "solver")
        assert (solver.type, solver.start, solver.min, solver.max) == ("Integer", "1", "0", "1")


@pytest.mark.parametrize("step", [1e-3, 1e-2, 1e-1])
def test_default_settings_reproduce_the_paper_to_1e_8_at_every_communication_step(fmu_path,
                                                                                 step):
    res = run(fmu_path, step)
    assert deviation(res, reference.solve_tight(res["time"])) <= 1e-8


def test_adaptive_error_falls_in_proportion_to_the_tolerance(fmu_path):
    """Dormand-Prince 5(4) with the error of its embedded fourth-order solution held at tol
    per step takes steps h ~ tol^(1/5), and its fifth-order solution's global error is
    ~ h^5 ~ tol: the slope of log error over log tolerance is 1. At communication steps of
    0.1 s the tolerance, not the communication points, sets the steps."""
    tols = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9]
    ref = None
    errs = []
    for tol in tols:
        res = run(fmu_path, 0.1, relative_tolerance=tol)
        ref = ref or reference.solve_tight(res["time"])
        errs.append(deviation(res, ref))
    slope = np.polyfit(np.log10(tols), np.log10(errs), 1)[0]
    assert 0.8 <= slope <= 1.25, (slope, errs)
    assert all(e <= 100 * tol for e, tol in zip(errs, tols)), errs
    assert all(a > b for a, b in zip(errs, errs[1:])), errs


def test_the_tolerance_comes_from_setup_experiment_else_from_the_default_experiment(fmu_path):
    default = run(fmu_path, 0.1)
    same = run(fmu_path, 0.1, relative_tolerance=1e-10)
    loose = run(fmu_path, 0.1, relative_tolerance=1e-5)
    for n in ERRORS:
        assert np.array_equal(default[n], same[n]), n
    ref = reference.solve_tight(default["time"])
    assert deviation(loose, ref) > 100 * deviation(default, ref)


def test_solver_0_is_rk4_of_h_max_and_converges_with_fourth_order(fmu_path):
    ref = None
    errs = []
    for h_max in (5e-3, 2.5e-3):  # 2 and 4 equal substeps of 10 ms
        res = run(fmu_path, 1e-2, start_values={"solver": 0, "h_max": h_max})
        ref = ref or reference.solve_tight(res["time"])
        errs.append(deviation(res, ref))
    assert 12 < errs[0] / errs[1] < 20, errs  # 2^4 = 16


def test_h_max_caps_the_adaptive_step_only_when_set(fmu_path):
    """h_max = 0 (the default) leaves the adaptive solver free; a cap costs evaluations and
    changes the steps (so the result, within the tolerance)."""
    free = run(fmu_path, 0.1)
    capped = run(fmu_path, 0.1, start_values={"h_max": 1e-3})
    ref = reference.solve_tight(free["time"])
    d = max(np.max(np.abs(free[n] - capped[n])) for n in ERRORS)
    assert 0 < d < 1e-8
    assert deviation(capped, ref) <= 1e-8


def test_every_communication_point_is_reached_exactly_and_never_passed():
    """The plant under torques switched at every communication point, at irregular points:
    the FMU's time after each step is exactly the importer's t + h, and the trajectory is the
    piecewise solution restarted at each point (a step past a point would have integrated
    with the old torque there)."""
    rng = np.random.default_rng(7)
    steps = rng.uniform(1e-3, 0.05, 200)
    torques = rng.uniform(-0.1, 0.1, (200, 2))
    p = dict(reference.PLANT)
    with Slave(PLANT, "plant") as s:
        s.initialize()
        state = np.array([p["x0"], p["y0"], p["theta0"], p["v0"], p["omega0"]])
        t, worst = 0.0, 0.0
        for h, (tau1, tau2) in zip(steps, torques):
            s.fmu.setReal([s.vr["tau1"], s.vr["tau2"]], [tau1, tau2])
            s.fmu.doStep(t, h)
            assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == t + h
            u1, u2 = tau1 + tau2, tau1 - tau2

            def rhs(_t, y):
                x, yy, th, v, w = y
                return [v * np.cos(th), v * np.sin(th), w, u1 / (p["m"] * p["r"]),
                        p["b"] * u2 / (2 * p["r"] * p["J"])]

            state = solve_ivp(rhs, (0, h), state, method="DOP853", rtol=1e-13,
                              atol=1e-13).y[:, -1]
            got = s.real("x", "y", "theta", "v", "omega")
            worst = max(worst, np.max(np.abs(np.array(got) - state)))
            t += h
    assert worst <= 1e-9, worst


def test_variable_communication_steps_follow_the_reference(fmu_path):
    rng = np.random.default_rng(3)
    points = np.concatenate([[0.0], np.cumsum(rng.uniform(1e-3, 0.08, 400))])
    points = points[points <= 20.0]
    ref = reference.solve_tight(points)
    with Slave(fmu_path) as s:
        s.initialize()
        worst = 0.0
        for i, (a, b) in enumerate(zip(points[:-1], points[1:])):
            s.fmu.doStep(a, b - a)
            got = s.real(*ERRORS)
            worst = max(worst, max(abs(g - ref[n][i + 1]) for g, n in zip(got, ERRORS)))
    assert worst <= 1e-8, worst


def steps_from(s, t0, n, h, outputs):
    """n communication steps of h from t0, the outputs after each."""
    out = []
    for k in range(n):
        s.fmu.doStep(t0 + k * h, h)
        out.append(s.real(*outputs))
    return out


@pytest.mark.parametrize("name", ["DiffDriveRobot", "DiffDrivePlant"])
def test_rollback_with_the_adaptive_solver_is_bit_identical(name):
    """The step size the adaptive solver carries to the next communication step is part of
    the FMU state: restoring a state (in memory, or serialized into a fresh instance)
    repeats the steps bit for bit."""
    path = str(ROOT / "target" / "fmu" / f"{name}.fmu")
    outputs = ERRORS + ("x", "y") if name == "DiffDriveRobot" else ("x", "y", "theta", "v")
    with Slave(path) as a, Slave(path) as b:
        a.initialize(tolerance=1e-7)
        b.initialize(tolerance=1e-7)
        steps_from(a, 0.0, 30, 0.05, outputs)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
        first = steps_from(a, 1.5, 30, 0.05, outputs)
        a.fmu.setFMUstate(state)
        assert steps_from(a, 1.5, 30, 0.05, outputs) == first
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        assert steps_from(b, 1.5, 30, 0.05, outputs) == first
        a.fmu.freeFMUstate(state)
        b.fmu.freeFMUstate(restored)


def test_an_invalid_tolerance_is_refused_by_setup_experiment(fmu_path):
    from fmpy.fmi1 import FMICallException
    for tol in (0.0, -1e-6, float("nan"), float("inf")):
        with Slave(fmu_path) as s:
            with pytest.raises(FMICallException):
                s.fmu.setupExperiment(tolerance=tol, startTime=0.0)
            assert "tolerance" in s.recorder.text() and "must be finite and > 0" in s.recorder.text()
