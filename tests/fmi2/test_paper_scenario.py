"""The paper's Section 5 scenario through fmpy.simulate_fmu, against the independent scipy
solution of the reduced equations (tests/support/reference.py)."""
import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.integrate import simpson

import reference


def simulate(fmu_path, step, **start_values):
    return simulate_fmu(fmu_path, start_time=0.0, stop_time=20.0, step_size=step,
                        output_interval=step, start_values=start_values)


def test_default_experiment_converges_to_the_path(fmu_path):
    res = simulate_fmu(fmu_path)  # DefaultExperiment: 0..20 s, step 0.01
    assert res["time"][-1] == pytest.approx(20.0)
    for name in ("e_y", "e_theta", "e_omega"):
        assert abs(res[name][-1]) < 1e-3, name
    # the initial errors are the paper's
    assert res["e_y"][0] == pytest.approx(0.5, abs=1e-15)
    assert res["e_theta"][0] == pytest.approx(0.2, abs=1e-15)
    assert res["e_omega"][0] == pytest.approx(0.1, abs=1e-12)
    # on the path the robot runs on the circle of radius 2 at v_ref
    assert np.hypot(res["x"][-1], res["y"][-1]) == pytest.approx(2.0, abs=1e-3)
    assert np.max(np.abs(res["v"] - 1.0)) < 1e-12


@pytest.mark.parametrize("step", [1e-3, 1e-2, 1e-1])
def test_trajectory_matches_scipy_solution_of_reduced_equations(fmu_path, step):
    res = simulate(fmu_path, step)
    ref = reference.solve(res["time"])
    for name in ("e_y", "e_theta", "e_omega", "rho_hat"):
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-6, f"{name}: max deviation {dev:.3e} at step {step}"
    # u2 of eq. (32) from the reference state
    assert np.max(np.abs(res["a_hat"] * res["rho_hat"] - 1.0)) < 1e-12


def test_lyapunov_function_v2_never_increases(fmu_path):
    """V2 = e_omega^2/2 + a/(2 gamma) (rho - rho_hat)^2, eq. (29), has V2' = -k2 e_omega^2."""
    res = simulate(fmu_path, 1e-3)
    a = 0.5 / (2 * 0.1 * 0.5)
    v2 = 0.5 * res["e_omega"] ** 2 + a / (2 * 2.0) * (1 / a - res["rho_hat"]) ** 2
    increase = np.max(np.diff(v2))
    assert increase <= 1e-12, f"V2 rose by {increase:.3e}"
    # integrated eq. (34): V2(0) - V2(T) = k2 * integral of e_omega^2
    dissipated = 2.0 * simpson(res["e_omega"] ** 2, x=res["time"])
    assert v2[0] - v2[-1] == pytest.approx(dissipated, rel=1e-7)


def test_result_does_not_depend_on_the_communication_step(fmu_path):
    coarse = simulate(fmu_path, 0.5)
    fine = simulate(fmu_path, 1e-3)
    idx = np.searchsorted(fine["time"], coarse["time"] - 1e-9)
    for name in ("x", "y", "theta", "rho_hat"):
        assert np.max(np.abs(coarse[name] - fine[name][idx])) < 1e-9, name


def test_straight_line_path_is_followed(fmu_path):
    res = simulate(fmu_path, 1e-2, path_type=1)
    assert res["y"][0] == pytest.approx(0.5)
    assert abs(res["e_y"][-1]) < 1e-3 and abs(res["y"][-1]) < 1e-3
    assert np.max(np.abs(res["e_y"] - res["y"])) < 1e-15
