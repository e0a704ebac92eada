"""The generic hostile cases of generic_cases.py on each of the three FMUs and each platform,
each in its own process."""
import os
import pathlib
import subprocess
import sys

import pytest

from fmus import NAMES

from platforms import PLATFORMS

HERE = pathlib.Path(__file__).resolve().parent
FMUS = HERE.parent / "target" / "fmu"


@pytest.mark.parametrize("platform", list(PLATFORMS))
@pytest.mark.parametrize("name", NAMES)
def test_generic_hostile_cases_leave_every_fmu_standing(name, platform):
    env = dict(os.environ, FMU_PLATFORM=platform)
    proc = subprocess.run([sys.executable, str(HERE / "generic_cases.py"),
                           str(FMUS / f"{name}.fmu")], capture_output=True, text=True,
                          timeout=300, cwd=HERE, env=env)
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    assert "generic cases: ok" in proc.stdout
