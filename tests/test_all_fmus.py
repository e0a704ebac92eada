"""The generic hostile cases of generic_cases.py on each of the three FMUs, each in its own
process."""
import pathlib
import subprocess
import sys

import pytest

HERE = pathlib.Path(__file__).resolve().parent
FMUS = HERE.parent / "target" / "fmu"


@pytest.mark.parametrize("name", ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"])
def test_generic_hostile_cases_leave_every_fmu_standing(name):
    proc = subprocess.run([sys.executable, str(HERE / "generic_cases.py"),
                           str(FMUS / f"{name}.fmu")], capture_output=True, text=True,
                          timeout=300, cwd=HERE)
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    assert "generic cases: ok" in proc.stdout
