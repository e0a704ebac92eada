"""The FMI 2.0 cases, each in its own process (support/cases.py), on the library of every
platform the FMUs were built for (platform_table.BUILT; through fmu-bridge under wine or qemu
off linux64): fmi2_cases.py on DiffDriveRobot (calling sequence, NULL and forged arguments,
bad values, steps that fail), and on every FMU of fmus.txt the generic cases of
fmi2_generic_cases.py (any FMU, driven from its model description) and the FMU-state cases of
fmi2_state_cases.py (ownership, forged states, extreme parameters, overlapping calls)."""
import pathlib

import pytest

import cases
from fmi2_cases import CASES as ROBOT_CASES
from fmi2_generic_cases import CASES as GENERIC_CASES
from fmi2_state_cases import CASES as STATE_CASES
from fmus import NAMES
from paths import FMUS
from platform_table import BUILT

HERE = pathlib.Path(__file__).resolve().parent


@pytest.mark.parametrize("case", sorted(ROBOT_CASES))
@pytest.mark.parametrize("platform", BUILT)
def test_robot_case_in_its_own_process(platform, case):
    cases.run(HERE / "fmi2_cases.py", FMUS / "DiffDriveRobot.fmu", case, platform)


@pytest.mark.parametrize("case", sorted(GENERIC_CASES))
@pytest.mark.parametrize("platform", BUILT)
@pytest.mark.parametrize("name", NAMES)
def test_generic_case_leaves_every_fmu_standing(name, platform, case):
    cases.run(HERE / "fmi2_generic_cases.py", FMUS / f"{name}.fmu", case, platform)


@pytest.mark.parametrize("case", sorted(STATE_CASES))
@pytest.mark.parametrize("platform", BUILT)
@pytest.mark.parametrize("name", NAMES)
def test_fmu_state_case_in_its_own_process(name, platform, case):
    cases.run(HERE / "fmi2_state_cases.py", FMUS / f"{name}.fmu", case, platform)
