"""The user-facing examples run and produce what they promise."""
import csv
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

from paths import ROOT
EXAMPLES = ROOT / "examples"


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


@pytest.mark.parametrize("path", ["lane-change", "figure-eight", "rectangle", "chicane.xodr",
                                  "LOCAL"])
def test_paper_scenario_follows_another_path_and_plots_it(tmp_path, path):
    """--path: a built-in path, a file of the FMU's resources, or a local file (here a copy
    of warehouse-loop.csv); the trajectory is drawn over the path R traced, and the
    projection R lies on the path (checked against the reference geometry for the file)."""
    import path_reference as pr
    if path == "LOCAL":
        local = tmp_path / "my-loop.csv"
        local.write_text(pr.csv_text(pr.warehouse_loop()))
        path = str(local)
    text = run("paper_scenario.py", "--path", path, "--out", str(tmp_path))
    name = pathlib.Path(path).stem
    for kind in ("paper_scenario", "fig3_errors", "fig4_u2", "trajectory", "a_hat"):
        ext = ".csv" if kind == "paper_scenario" else ".png"
        assert (tmp_path / f"{kind}_{name}{ext}").stat().st_size > 1000, kind
    assert f"on the path {path}" in text and "arc length travelled" in text
    with open(tmp_path / f"paper_scenario_{name}.csv") as f:
        rows = list(csv.DictReader(f))
    assert float(rows[-1]["time"]) == 20.0 and float(rows[-1]["s"]) > 15.0
    assert abs(float(rows[0]["e_y"]) - 0.5) < 1e-12, "the paper's start errors"
    if path.endswith(".csv"):
        chain = pr.warehouse_loop()
        for row in rows[::200]:
            theta_r = float(row["theta"]) - float(row["e_theta"])
            e_y = float(row["e_y"])
            xr = float(row["x"]) + e_y * np.sin(theta_r)
            yr = float(row["y"]) - e_y * np.cos(theta_r)
            x, y, _ = chain.pose(float(row["s"]))
            assert np.hypot(xr - x, yr - y) < 1e-6, row["time"]


def test_paths_draws_every_path_with_its_joints_from_the_fmu(tmp_path):
    """examples/paths.py: the book's pictures; each run stays on its path (it starts there
    with the true estimate) and passes the joints the path has on that length."""
    text = run("paths.py", "--out", str(tmp_path))
    for stem in ("lane-change", "figure-eight", "rounded-rectangle", "s-bend", "chicane",
                 "warehouse-loop"):
        assert (tmp_path / f"path_{stem}.png").stat().st_size > 1000, stem
    assert (tmp_path / "paths.png").stat().st_size > 1000
    # lane change: 7 segments, 6 joints, plus its start and end within 30 m
    assert "lane change:   30.00 m, 8 joints passed, |c_r| <= 0.499 1/m" in text, text
    assert "chicane.xodr:" in text and "|c_r| <= 0.251 1/m" in text, text


def test_paper_scenario_shows_both_laws_side_by_side_for_an_offset_centre_of_mass(tmp_path):
    text = run("paper_scenario.py", "--c", "0.1", "--adapt-coupling", "--out", str(tmp_path))
    steady = [float(line.split("= ")[1].split()[0]) for line in text.splitlines()
              if "max |e_y| over [15, 20] s" in line]
    assert len(steady) == 2 and steady[0] > 5e-2 and steady[1] < 1e-3, text
    with open(tmp_path / "paper_scenario_c0.1_coupling.csv") as f:
        rows = list(csv.DictReader(f))
    assert abs(float(rows[-1]["e_y"])) < 1e-4 and float(rows[-1]["time"]) == 20.0
    assert abs(float(rows[-1]["mu_hat"]) - 0.9) < 0.01, "mu_hat -> m c"
    for name in ("fig3_errors", "fig4_u2", "trajectory", "a_hat"):
        assert (tmp_path / f"{name}_c0.1_coupling.png").stat().st_size > 1000, name
    assert not (tmp_path / "fig3_errors.png").exists(), "the c = 0 plots keep their names"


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


def sweep_table(out):
    with open(out / "robustness_sweep.csv") as f:
        return list(csv.DictReader(f))


def test_robustness_sweep_on_a_dask_cluster_gives_the_numbers_of_the_in_process_run(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1, started in a
    directory without the FMU or the script: the sweep through --scheduler ships the FMU
    itself and gives the in-process LocalCluster's table, byte for byte."""
    local, remote, cluster = tmp_path / "local", tmp_path / "remote", tmp_path / "cluster"
    cluster.mkdir()
    text = run("robustness_sweep.py", "--quick", "--workers", "1", "--out", str(local))
    assert "12 runs (0 stopped early) on 1 workers" in text
    dask = pathlib.Path(sys.executable).parent / "dask"
    file = cluster / "scheduler.json"
    env = dict(os.environ, DASK_TEMPORARY_DIRECTORY=str(cluster))  # the scratch space
    procs = [subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(file)], cwd=cluster,
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen(
                [str(dask), "worker", "--scheduler-file", str(file), "--nthreads", "1",
                 "--no-dashboard", "--local-directory", str(cluster)], cwd=cluster, env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        for _ in range(600):
            if file.exists():
                break
            time.sleep(0.1)
        address = json.loads(file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        with Client(address) as client:
            client.wait_for_workers(2, timeout=120)
        text = run("robustness_sweep.py", "--quick", "--scheduler", address, "--out",
                   str(remote))
        assert "12 runs (0 stopped early) on 2 workers" in text
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=60)
    assert (remote / "robustness_sweep.csv").read_bytes() == \
        (local / "robustness_sweep.csv").read_bytes()
    assert (remote / "robustness_sweep.png").stat().st_size > 10000
    rows = sweep_table(remote)
    assert len(rows) == 12
    coupling = [r for r in rows if r["law"] == "coupling"]
    assert all(float(r["steady_e_y"]) < 1e-3 for r in coupling)
    paper_off_axle = [r for r in rows if r["law"] == "paper" and float(r["c"]) == 0.1]
    assert all(float(r["steady_e_y"]) > 5e-2 for r in paper_off_axle), "the paper's law keeps c"
    estimates = [(float(r["beta_hat"]), float(r["mu_hat"])) for r in coupling
                 if float(r["c"]) == 0.1]
    for beta_hat, mu_hat in estimates:
        assert abs(beta_hat - 2 * 0.1 * 9 * 0.1 / 0.5) < 0.05 and abs(mu_hat - 0.9) < 0.1


def test_cosim_examples_write_csv_and_plot_against_the_monolithic_fmu(tmp_path):
    for script, stem in (("cosim_master.py", "cosim"), ("cosim_libcosim.py", "libcosim"),
                         ("cosim_ssp.py", "ssp")):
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


def test_quickstart_lists_the_parameters_with_units_and_plots_e_y(tmp_path):
    """The README's ten lines (examples/quickstart.py), run where a user runs them: in a
    folder with target/fmu/DiffDriveRobot.fmu."""
    (tmp_path / "target").mkdir()
    (tmp_path / "target" / "fmu").symlink_to(ROOT / "target" / "fmu")
    proc = subprocess.run([sys.executable, str(EXAMPLES / "quickstart.py")], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split()[1:3] for line in proc.stdout.splitlines()}
    assert rows["m"] == ["9.0", "kg"] and rows["J"] == ["0.5", "kg.m2"], rows
    assert rows["path_type"][0] == "0" and rows["adapt_coupling"][0] == "false"
    assert (tmp_path / "e_y.png").stat().st_size > 10000


# quickstart.py is the README's ten lines, with no options
@pytest.mark.parametrize("example", sorted(p.name for p in EXAMPLES.glob("*.py")
                                           if p.name != "quickstart.py"))
def test_every_example_explains_itself_whole_in_its_help(example):
    """`--help` prints the example's whole description (its module docstring), not a line cut
    mid-sentence, and runs nothing."""
    import ast
    doc = ast.get_docstring(ast.parse((EXAMPLES / example).read_text()))
    proc = subprocess.run([sys.executable, str(EXAMPLES / example), "--help"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    first_paragraph = " ".join(doc.split("\n\n")[0].split())
    assert first_paragraph.endswith("."), first_paragraph
    assert first_paragraph in " ".join(proc.stdout.split()), proc.stdout


def test_the_readmes_own_road_runs_as_printed_beside_the_file(tmp_path):
    """The README's "Your own road", copied from it as printed, run in a folder that holds
    `my-road.xodr` (here the shipped s-bend) and target/fmu/: the robot ends on the road."""
    readme = (ROOT / "README.md").read_text()
    code = readme.split("### Your own road", 1)[1].split("```python\n", 1)[1].split("```")[0]
    (tmp_path / "target").mkdir()
    (tmp_path / "target" / "fmu").symlink_to(ROOT / "target" / "fmu")
    shutil.copy(ROOT / "fmu-src/robot-common/resources/s-bend.xodr", tmp_path / "my-road.xodr")
    proc = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    e_y = float(proc.stdout.split("e_y at the end: ")[1].split()[0])
    assert abs(e_y) < 1e-2, proc.stdout
