"""Plant and controller as separate FMUs, coupled by a master written with fmpy's low-level
API (examples/cosim_master.py) and by libcosim (examples/cosim_libcosim.py): both agree
with the monolithic DiffDriveRobot within what the communication step explains, and the
deviation shrinks about linearly as the step is halved (a first-order coupling)."""

import numpy as np
import pytest
from cosim_libcosim import simulate_libcosim
from cosim_master import deviation, simulate_coupled, simulate_monolithic

STEPS = (0.004, 0.002, 0.001)


@pytest.mark.parametrize("simulate, at_1ms", [(simulate_coupled, 5e-4),
                                              (simulate_libcosim, 1.5e-3)])
def test_coupled_run_converges_linearly_to_the_monolithic_fmu(fmu_path, simulate, at_1ms):
    devs = [deviation(simulate(h), simulate_monolithic(h)) for h in STEPS]
    assert devs[-1] <= at_1ms, devs
    for coarse, fine in zip(devs, devs[1:]):
        assert 1.7 < coarse / fine < 2.3, devs


def test_coupled_run_follows_the_path_like_the_paper(fmu_path):
    res = simulate_coupled(1e-3)
    for name in ("e_y", "e_theta", "e_omega"):
        assert abs(res[name][-1]) < 1e-3, name
    assert np.hypot(res["x"][-1], res["y"][-1]) == pytest.approx(2.0, abs=1e-3)


def test_libcosim_and_fmpy_master_give_the_same_trajectory_within_the_step(fmu_path):
    h = 1e-3
    a, b = simulate_coupled(h), simulate_libcosim(h)
    assert deviation(b, a) < 1e-3
