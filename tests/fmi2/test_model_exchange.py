"""Model Exchange of the three built FMUs, integrated by fmpy's own solvers (CVode, Euler),
against the independent scipy solutions of tests/support/reference.py, the same FMU's Co-Simulation,
and physical invariants."""
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import reference
from fmus import NAMES
from paths import FMUS

ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")


def me(name, **kwargs):
    return simulate_fmu(str(FMUS / f"{name}.fmu"), fmi_type="ModelExchange", **kwargs)


STATES = {
    "DiffDriveRobot": ["x", "y", "theta", "phi1_dot", "phi2_dot", "rho_hat", "s", "b_x", "b_y",
                       "beta_hat", "mu_hat"],
    "DiffDrivePlant": ["x", "y", "theta", "phi1_dot", "phi2_dot"],
    "AdaptivePathController": ["rho_hat", "beta_hat", "mu_hat"],
}


@pytest.mark.parametrize("name", NAMES)
def test_each_fmu_offers_model_exchange_with_its_states_and_derivatives(name):
    md = read_model_description(str(FMUS / f"{name}.fmu"))
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == name
    states = [d.variable.derivative for d in md.derivatives]
    for der, state in zip(md.derivatives, states):
        assert der.variable.name == f"der({state.name})"
        assert state.variability == "continuous" and state.type == "Real"
    if name in STATES:
        assert [s.name for s in states] == STATES[name]
        # the robot: clearance_left and joint_switch; the controller: clearance_left
        indicators = {"DiffDrivePlant": 0, "AdaptivePathController": 1, "DiffDriveRobot": 2}
        assert md.numberOfEventIndicators == indicators[name]


def test_cvode_reproduces_the_independent_paper_solution():
    res = me("DiffDriveRobot", relative_tolerance=1e-10, output_interval=0.01)
    assert res["time"][-1] == pytest.approx(20.0)
    ref = reference.solve(res["time"])
    for name in ERRORS:
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-7, f"{name}: max deviation {dev:.3e}"


def test_fmpy_euler_converges_at_first_order():
    """Explicit Euler of fmpy through GetDerivatives/SetContinuousStates (one step per output
    interval): halving the step halves the error against the scipy solution."""
    errors = []
    for step in (2e-3, 1e-3, 5e-4):
        res = me("DiffDriveRobot", solver="Euler", step_size=step, output_interval=step,
                 stop_time=5.0)
        ref = reference.solve(res["time"])
        errors.append(max(np.max(np.abs(res[n] - ref[n])) for n in ERRORS))
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(1.8 < r < 2.2 for r in ratios), (errors, ratios)


@pytest.mark.parametrize("name", NAMES)
def test_model_exchange_and_co_simulation_of_the_same_fmu_agree(name):
    me_res = me(name, relative_tolerance=1e-10, output_interval=0.01)
    cs_res = simulate_fmu(str(FMUS / f"{name}.fmu"), output_interval=0.01)
    assert len(me_res) == len(cs_res) == 2001
    for field in cs_res.dtype.names[1:]:
        scale = 1.0 + np.max(np.abs(cs_res[field]))
        dev = np.max(np.abs(me_res[field] - cs_res[field])) / scale
        assert dev <= 1e-7, f"{name}.{field}: relative deviation {dev:.3e}"


def test_the_plant_alone_conserves_kinetic_energy_at_zero_torque():
    """With tau = 0 nothing does work: T = m v^2 / 2 + J omega^2 / 2 (J about P) is constant,
    while the centre-of-mass offset c trades energy between v and omega."""
    m, j = 9.0, 0.5
    res = me("DiffDrivePlant", relative_tolerance=1e-11, output_interval=0.01,
             start_values={"c": 0.05, "omega_0": 2.0, "v_0": 0.5})
    energy = 0.5 * m * res["v"] ** 2 + 0.5 * j * res["omega"] ** 2
    assert np.ptp(res["v"]) > 0.05, "the coupling moves energy between v and omega"
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift <= 1e-8, f"energy drift {drift:.3e}"


def test_the_plant_under_constant_torques_follows_the_body_frame_solution():
    res = me("DiffDrivePlant", relative_tolerance=1e-11, output_interval=0.01,
             start_values={"tau1": reference.PLANT["tau1"], "tau2": reference.PLANT["tau2"]})
    ref = reference.plant_solution(res["time"])
    for name in ("x", "y", "theta", "v", "omega"):
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-7, f"{name}: max deviation {dev:.3e}"


def test_a_robot_aimed_at_the_centre_of_curvature_ends_the_run_there_with_a_warning():
    """e_theta = pi/2 heads P at the centre of the circle, omega(0) = omega_d(0) + e_omega(0)
    = 0 and a huge J keep it on the radius: x(t) = 0.5 - t. The event indicator
    1 - c_r e_y - 0.001 = x / 2 - 0.001 reaches 0 at t = 0.498 s, where the run ends."""
    messages = []
    res = me("DiffDriveRobot", relative_tolerance=1e-10, output_interval=0.01,
             start_values=dict(J=1e6, k1=1e-9, e_y_0=1.5, e_theta_0=math.pi / 2,
                               e_omega_0=1.5),
             debug_logging=True, logger=lambda *m: messages.append(m))
    assert res["time"][-1] == pytest.approx(0.498, abs=1e-6)
    assert res["x"][-1] == pytest.approx(0.002, abs=1e-6)
    warnings = [m[4].decode() for m in messages if m[2] == 1]
    assert len(warnings) == 1 and "terminateSimulation at t = 0.498" in warnings[0], warnings
    assert "clearance_left" in warnings[0] and "centre of curvature" in warnings[0]
    assert all(np.isfinite(res[n]).all() for n in res.dtype.names)


def test_the_controller_alone_runs_in_model_exchange_with_its_inputs_held():
    """Inputs held at the paper's start: rho_hat of eq. (33) is linear in time."""
    res = me("AdaptivePathController", relative_tolerance=1e-10, output_interval=0.01)
    ref = reference.controller_solution(res["time"])
    for name in ("rho_hat", "tau1", "tau2", "e_y", "e_theta"):
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-9, f"{name}: max deviation {dev:.3e}"


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpys_cvode_looks_ahead_past_the_stop_time_within_what_the_fmus_allow(fmi):
    """fmpy passes the stop time to a Model Exchange FMU and its CVode evaluates past it
    (trial steps beyond the last output point, at most its max step (stop - start)/50): the
    FMUs refuse to compute past the stop time only beyond that look-ahead (the glue's
    `look_ahead`), so the run ends normally. Measured here, not assumed: the largest time
    fmpy sets is past the stop, and within 1/50 of the run."""
    import re
    times = []

    def log(call):
        found = re.match(r"fmi[23]SetTime\(.*time=([-+0-9.e]+)\) -> OK", call)
        if found:
            times.append(float(found.group(1)))
        assert " -> Error" not in call, call

    fmu = FMUS / f"DiffDriveRobot.fmu" if fmi == 2 else FMUS / "fmi3" / "DiffDriveRobot.fmu"
    res = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=5.0,
                       relative_tolerance=1e-6, fmi_call_logger=log)
    assert res["time"][-1] == 5.0
    assert 5.0 < max(times) <= 5.0 + 5.0 / 50, max(times)
