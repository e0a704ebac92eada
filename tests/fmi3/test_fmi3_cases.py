"""The FMI 3.0 cases of fmi3_cases.py, each in its own process (support/cases.py), on every
FMU of fmus.txt: NULL and forged instances in all 75 functions, bad instantiation, NULL arrays
and wrong counts, unknown and mistyped value references, NaN, forged Boolean bytes, DoStep's
arguments, the singularity, FMU states, logging off, every function in every state against
the glue's calling-sequence tables, threads, a call from the logger. linux64 only: the FMI
3.0 libraries are the FMI 2.0 ones, which test_fmi2_cases.py runs on every platform."""
import pathlib
import xml.etree.ElementTree as ET
import zipfile

import pytest

import cases
from fmi3_cases import CASES
from fmus import NAMES
from paths import FMUS3

HERE = pathlib.Path(__file__).resolve().parent


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("name", NAMES)
def test_fmi3_case_in_its_own_process(name, case):
    fmu = FMUS3 / f"{name}.fmu"
    xml = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    have = {n for v in xml.find("ModelVariables") for n in (v.get("name"), v.tag)}
    missing = [v for v in getattr(CASES[case], "needs", ()) if v not in have]
    if missing:
        pytest.skip(f"{name} has no {', '.join(missing)}, which this case is about")
    cases.run(HERE / "fmi3_cases.py", FMUS3 / f"{name}.fmu", case)
