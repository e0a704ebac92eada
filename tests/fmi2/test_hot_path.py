"""No heap allocation on the hot paths of DiffDriveRobot: fmi2DoStep, fmi2GetReal of every
output, a Model Exchange evaluation (fmi2SetTime, fmi2SetContinuousStates,
fmi2GetDerivatives, fmi2GetEventIndicators), and a directional derivative of the state
derivatives (fmi2GetDirectionalDerivative, the columns of a solver's Jacobian; after an
instance's first, which finds the variables' roles once), counted by the benchmark's counting allocator
around the same FMI functions linked into one process (examples/bench/src/main.rs)."""
import re
import subprocess
import zipfile

from paths import ROOT
BENCH = ROOT / "target" / "release" / "bench"


def test_no_heap_allocation_per_step_get_evaluation_or_directional_derivative(fmu_path, tmp_path):
    assert BENCH.exists(), "build it with cargo build --release -p bench"
    zipfile.ZipFile(fmu_path).extractall(tmp_path)
    proc = subprocess.run([str(BENCH), str(tmp_path / "binaries" / "linux64" / "DiffDriveRobot.so"),
                           str(tmp_path / "modelDescription.xml"), "alloc"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    counts = dict(re.findall(r"(alloc_per_\w+)=([\d.e+-]+)", proc.stdout))
    assert set(counts) == {"alloc_per_step", "alloc_per_get", "alloc_per_me",
                           "alloc_per_directional"}, proc.stdout
    assert all(float(v) == 0.0 for v in counts.values()), counts
