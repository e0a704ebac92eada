"""The one runner of "each case in its own process": a case module (fmi2/fmi2_cases.py, ...)
has `CASES` ({name: function of a library}) and `LIBRARY` (the class that opens the FMU);
`run` starts support/run_case.py on one case, so that a crash or a hang is that case's failed
test, not a lost run."""
import os
import subprocess
import sys

from paths import TESTS

RUNNER = TESTS / "support" / "run_case.py"


def run(cases_file, fmu, case, platform="linux64", timeout=600):
    """Runs `case` of `cases_file` on `fmu` (through the library of `platform`) in a fresh
    Python process; fails with its output unless it printed "<case>: ok"."""
    env = dict(os.environ, FMU_PLATFORM=platform)
    proc = subprocess.run([sys.executable, str(RUNNER), str(cases_file), str(fmu), case],
                          capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=cases_file.parent)
    assert proc.returncode == 0 and f"{case}: ok" in proc.stdout, (
        f"{case} on {platform} exited with {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
