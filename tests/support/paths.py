"""Where things are: the repository, the FMUs build-fmu writes, the examples."""
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
TESTS = ROOT / "tests"
FMUS = ROOT / "target" / "fmu"
FMUS3 = FMUS / "fmi3"
EXAMPLES = ROOT / "examples"
