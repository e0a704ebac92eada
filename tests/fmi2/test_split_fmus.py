"""DiffDrivePlant and AdaptivePathController on their own, against physics and against the
monolithic DiffDriveRobot they are cut from."""

import numpy as np
import pytest
from fmpy import simulate_fmu
from paths import FMUS



def test_plant_fmu_conserves_kinetic_energy_at_zero_torque_with_offset_mass():
    m, J = 9.0, 0.5
    res = simulate_fmu(str(FMUS / "DiffDrivePlant.fmu"), stop_time=100.0, output_interval=0.1,
                       start_values={"c": 0.05, "omega_0": 0.8})
    energy = 0.5 * m * res["v"] ** 2 + 0.5 * J * res["omega"] ** 2
    drift = np.max(np.abs(energy / energy[0] - 1.0))
    assert drift <= 1e-9, drift
    assert np.ptp(res["v"]) > 1e-3, "with c != 0 energy moves between v and omega"


def test_controller_fmu_computes_the_monolithic_control_law_at_the_start():
    names = ["tau1", "tau2", "u1", "u2", "omega_d", "e_omega", "e_y", "e_theta", "a_hat"]
    mono = simulate_fmu(str(FMUS / "DiffDriveRobot.fmu"), stop_time=0.01, output_interval=0.01)
    ctrl = simulate_fmu(str(FMUS / "AdaptivePathController.fmu"), stop_time=0.01,
                        output_interval=0.01)
    for name in names:
        assert ctrl[name][0] == pytest.approx(mono[name][0], abs=1e-12), name


def test_controller_integrates_rho_hat_from_held_measurements():
    """With the inputs held, rho_hat' of eq. (33) is constant: rho_hat is linear in time."""
    res = simulate_fmu(str(FMUS / "AdaptivePathController.fmu"), stop_time=1.0,
                       output_interval=0.1, start_values={"omega": 0.3})
    rho = res["rho_hat"]
    steps = np.diff(rho)
    assert np.max(np.abs(steps - steps[0])) < 1e-15 * 10
    assert abs(steps[0]) > 1e-3


def test_controller_starts_from_any_measured_pose_on_either_side_of_the_centre():
    """Before the first sample the controller takes the side of the centre from the
    measurement: a robot at (-1.5, 0) heading -pi/2 is 0.5 m inside the circle."""
    res = simulate_fmu(str(FMUS / "AdaptivePathController.fmu"), stop_time=0.1,
                       output_interval=0.1,
                       start_values={"x": -1.5, "y": 0.0, "theta": -np.pi / 2})
    assert res["e_y"][0] == pytest.approx(0.5, abs=1e-12)
    assert res["e_theta"][0] == pytest.approx(0.0, abs=1e-12)
