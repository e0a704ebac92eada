"""Each hostile case of hostile_cases.py in its own process: a crash is a failure, not a
lost test run."""
import pathlib
import subprocess
import sys

import pytest

from hostile_cases import CASES

HERE = pathlib.Path(__file__).resolve().parent


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_case_in_its_own_process(fmu_path, case):
    proc = subprocess.run([sys.executable, str(HERE / "hostile_cases.py"), fmu_path, case],
                          capture_output=True, text=True, timeout=300, cwd=HERE)
    assert proc.returncode == 0, (
        f"{case} exited with {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    assert f"{case}: ok" in proc.stdout
