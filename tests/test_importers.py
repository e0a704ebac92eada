"""All three FMUs pass fmpy's validator and fmu-manipulation-toolbox's checker."""
import pathlib
import subprocess
import sys

import pytest
from fmpy.validation import validate_fmu

FMUS = pathlib.Path(__file__).resolve().parent.parent / "target" / "fmu"
NAMES = ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"]


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problems_in(name):
    assert validate_fmu(str(FMUS / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", NAMES)
def test_fmutool_check_finds_the_fmu_compliant(name):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    proc = subprocess.run([str(fmutool), "-input", str(FMUS / f"{name}.fmu"), "-check"],
                          capture_output=True, text=True, timeout=120)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    assert "seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text
    assert "ERROR" not in text, text


@pytest.mark.parametrize("name", NAMES)
def test_fmu_carries_documentation_of_every_variable_and_an_icon(name):
    import zipfile

    from fmpy import read_model_description

    path = FMUS / f"{name}.fmu"
    with zipfile.ZipFile(path) as z:
        html = z.read("documentation/index.html").decode()
        icon = z.read("model.png")
    assert icon.startswith(b"\x89PNG\r\n\x1a\n")
    md = read_model_description(str(path))
    for v in md.modelVariables:
        assert f"<code>{v.name}</code>" in html, v.name
        if v.unit:
            assert f"<td>{v.unit}</td>" in html, (v.name, v.unit)
    assert "a = b/(2 r J)" in html, "the corrected eq. (25)"
    assert "eq. (14)" in html.replace("Eq.", "eq.")
