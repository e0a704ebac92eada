"""Each case of state_cases.py (extreme parameters, FMU-state ownership, forged
states) in its own process, for every FMU on every platform: a crash is a failed test."""
import os
import pathlib
import subprocess
import sys

import pytest

from fmus import NAMES
from platforms import PLATFORMS
from state_cases import CASES

HERE = pathlib.Path(__file__).resolve().parent
FMUS = HERE.parent / "target" / "fmu"


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("platform", list(PLATFORMS))
@pytest.mark.parametrize("name", NAMES)
def test_state_case_in_its_own_process(name, platform, case):
    env = dict(os.environ, FMU_PLATFORM=platform)
    proc = subprocess.run([sys.executable, str(HERE / "state_cases.py"),
                           str(FMUS / f"{name}.fmu"), case], capture_output=True, text=True,
                          timeout=300, cwd=HERE, env=env)
    assert proc.returncode == 0, (
        f"{case} on {platform} exited with {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    assert f"{case}: ok" in proc.stdout
