"""The FMUs build-fmu built, from the list it writes (target/fmu/fmus.txt): the tests of the
built FMUs that apply to any FMU are parametrized over it, so a new FMU is tested without a
line of test code."""
from paths import FMUS as FMUS_DIR

DIR = FMUS_DIR
LIST = DIR / "fmus.txt"
NAMES = LIST.read_text().split() if LIST.exists() else []
assert NAMES, f"{LIST} is missing or empty: run `cargo run --release -p build-fmu` first"
