"""All three FMUs pass fmpy's validator and fmu-manipulation-toolbox's checker."""
import pathlib
import subprocess
import sys

import pytest
from fmpy.validation import validate_fmu

FMUS = pathlib.Path(__file__).resolve().parent.parent / "target" / "fmu"
NAMES = ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problems_in(name):
    assert validate_fmu(str(FMUS / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", NAMES)
def test_fmutool_check_finds_the_fmu_compliant(name):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    proc = subprocess.run([str(fmutool), "-input", str(FMUS / f"{name}.fmu"), "-check"],
                          capture_output=True, text=True, timeout=120)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    assert "seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text
    assert "ERROR" not in text, text
