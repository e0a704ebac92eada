"""The fmi-cross-check layout written by `build-fmu --cross-check target/cross-check`:
fmpy's vendor-repository validator finds no problem, and every FMU simulated by fmpy with its
`_in.csv` reproduces its `_ref.csv` (an independent scipy solution)."""
import subprocess
import sys

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file

from paths import ROOT
REPO = ROOT / "target" / "cross-check"
MODELS = REPO / "fmus" / "2.0" / "cs" / "linux64" / "build-fmu"


def model_dirs():
    return sorted(p for p in MODELS.glob("*/*") if p.is_dir())


def test_vendor_repo_validator_finds_no_problems():
    assert len(model_dirs()) == 3, f"run build-fmu --cross-check {REPO} first"
    proc = subprocess.run([sys.executable, "-m", "fmpy.cross_check.validate_vendor_repo",
                           str(REPO)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "0 problems found" in proc.stdout, proc.stdout
    assert "Validated 3 FMUs" in proc.stdout, proc.stdout


@pytest.mark.parametrize("model_dir", model_dirs(), ids=lambda p: p.name)
def test_fmu_reproduces_its_independent_reference(model_dir):
    name = model_dir.name
    opt = read_ref_opt_file(str(model_dir / f"{name}_ref.opt"))
    ref = read_csv(str(model_dir / f"{name}_ref.csv"))
    inputs = model_dir / f"{name}_in.csv"
    res = simulate_fmu(str(model_dir / f"{name}.fmu"), start_time=opt["StartTime"],
                       stop_time=opt["StopTime"], output_interval=opt["StepSize"],
                       input=read_csv(str(inputs)) if inputs.exists() else None)
    assert len(res) == len(ref)
    for column in ref.dtype.names[1:]:
        dev = np.max(np.abs(res[column] - ref[column]))
        assert dev <= 1e-6, f"{name}.{column}: {dev:.2e}"
