"""OpenModelica's OMSimulator runs the shipped SSP archive as it is, when OMSIMULATOR names
its executable (built by hand: the book's "Tests and fuzzing", "The independent checkers");
without it these tests skip, saying so. The coupled run agrees with DiffDriveRobot as
libcosim's does (a first-order coupling: 8e-4 at 1 ms)."""
import csv
import os
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from paths import FMUS

OMSIMULATOR = os.environ.get("OMSIMULATOR")
pytestmark = pytest.mark.skipif(not OMSIMULATOR, reason="OMSIMULATOR names no executable")


def run(archive, tmp_path, *flags):
    result = tmp_path / "result.csv"
    shutil.copy(archive, tmp_path / archive.name)
    proc = subprocess.run([OMSIMULATOR, *flags, f"--resultFile={result.name}", archive.name],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "error" not in proc.stdout.lower(), proc.stdout[-3000:]
    with open(result) as f:
        rows = csv.reader(f)
        head = next(rows)
        table = np.array([[float(x) for x in row] for row in rows])
    return proc.stdout, {name.split(".")[-2] + "." + name.split(".")[-1] if "." in name else name:
                         table[:, i] for i, name in enumerate(head)}


def test_the_shipped_archive_runs_and_follows_the_monolith_as_libcosim_does(tmp_path):
    log, res = run(FMUS / "DiffDriveSystem.ssp", tmp_path, "--stopTime=20")
    assert res["time"][-1] == 20.0
    mono = simulate_fmu(str(FMUS / "DiffDriveRobot.fmu"), stop_time=20.0, step_size=1e-3,
                        output_interval=1e-3)
    idx = np.searchsorted(mono["time"], res["time"] - 1e-9)
    deviation = max(np.max(np.abs(res[f"{c}.{n}"] - mono[n][idx]))
                    for c, n in (("plant", "x"), ("plant", "y"), ("controller", "e_y"),
                                 ("controller", "e_theta")))
    assert deviation <= 1e-3, deviation
