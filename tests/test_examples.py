"""The user-facing examples run and produce what they promise."""
import csv
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
sys.path.insert(0, str(EXAMPLES))


def run(script, *args):
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                          text=True, timeout=600, cwd=ROOT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_paper_scenario_writes_csv_and_the_papers_figures(tmp_path):
    text = run("paper_scenario.py", "--out", str(tmp_path))
    for name in ("paper_scenario.csv", "fig3_errors.png", "fig4_u2.png", "trajectory.png"):
        assert (tmp_path / name).stat().st_size > 1000, name
    assert "final e_y" in text
    with open(tmp_path / "paper_scenario.csv") as f:
        rows = list(csv.DictReader(f))
    assert abs(float(rows[-1]["e_y"])) < 1e-3 and float(rows[-1]["time"]) == 20.0


def test_speed_profile_is_followed_through_the_v_ref_input():
    from speed_profile import PROFILE, simulate

    res = simulate()
    v_ref = np.interp(res["time"], PROFILE["time"], PROFILE["v_ref"])
    # a first-order speed loop lags a ramp of slope s by s / k_v (0.5 m/s^2 / 5 1/s), and
    # the input held over each 0.01 s step adds s h / 2
    assert np.max(np.abs(res["v"] - v_ref)) < 0.5 / 5 + 0.5 * 0.01 / 2 + 1e-4
    assert abs(res["v"][-1] - 1.0) < 1e-3 and abs(res["e_y"][-1]) < 0.05
    assert np.ptp(res["v"]) > 0.9, "the profile reached the FMU"
    run("speed_profile.py")


def test_robustness_sweep_tabulates_final_errors_and_estimates(tmp_path):
    text = run("robustness_sweep.py", "--quick", "--out", str(tmp_path))
    data = np.genfromtxt(tmp_path / "sweep.csv", delimiter=",", names=True)
    assert len(data) == 4 and (tmp_path / "sweep.png").exists()
    on_axle = data[data["c"] == 0.0]
    assert np.all(on_axle["final_e_y"] < 1e-3), "c = 0: the paper's case converges"
    assert np.all(data["final_e_y"] < 0.1)
    assert "a_hat(20)" in text


def test_cosim_examples_write_csv_and_plot_against_the_monolithic_fmu(tmp_path):
    for script, stem in (("cosim_master.py", "cosim"), ("cosim_libcosim.py", "libcosim")):
        text = run(script, "--step", "0.01", "--out", str(tmp_path))
        assert "max deviation" in text
        assert (tmp_path / f"{stem}_0.01.csv").stat().st_size > 10000
        assert (tmp_path / f"{stem}.png").stat().st_size > 10000


def test_model_exchange_example_reports_cvode_and_euler_against_the_reference():
    lines = run("model_exchange.py").splitlines()
    assert len(lines) == 6
    deviations = [float(line.split("max deviation ")[1].split(",")[0]) for line in lines]
    assert deviations[0] > deviations[1] > deviations[2] and deviations[2] < 1e-7, lines
    assert 1.8 < deviations[3] / deviations[4] < 2.2 and 1.8 < deviations[4] / deviations[5] < 2.2
