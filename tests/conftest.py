"""Shared fixtures: the built FMU (scripts/test builds it with build-fmu first)."""
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"


@pytest.fixture(scope="session")
def fmu_path():
    if not FMU.exists():
        pytest.fail(f"{FMU} is missing: run `cargo run --release -p build-fmu` first")
    return str(FMU)


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(fmu_path)
