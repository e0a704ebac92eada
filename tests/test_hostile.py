"""Each hostile case of hostile_cases.py in its own process: a crash is a failure, not a
lost test run. On linux64 the library is called directly; on the other platforms through
fmu-bridge under wine or qemu (raw_fmu.py), so every platform gets the same guarantees."""
import os
import pathlib
import subprocess
import sys

import pytest

from hostile_cases import CASES
from platforms import PLATFORMS

HERE = pathlib.Path(__file__).resolve().parent


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("platform", list(PLATFORMS))
def test_hostile_case_in_its_own_process(fmu_path, platform, case):
    env = dict(os.environ, FMU_PLATFORM=platform)
    proc = subprocess.run([sys.executable, str(HERE / "hostile_cases.py"), fmu_path, case],
                          capture_output=True, text=True, timeout=300, cwd=HERE, env=env)
    assert proc.returncode == 0, (
        f"{case} on {platform} exited with {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    assert f"{case}: ok" in proc.stdout
