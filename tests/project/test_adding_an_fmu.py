"""The example FMU of the book's "Adding an FMU" (FirstOrderLag, built by build-fmu into
target/fmu/examples/): it carries nothing of the robot, it is exact against its closed-form
solution in both interfaces and both standards, the generic hostile cases leave it standing;
and the shipped FMUs' documentation pages stand alone."""
import re
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import cases
from paths import FMUS, TESTS

EXAMPLES = FMUS / "examples"
LAG = EXAMPLES / "FirstOrderLag.fmu"
LAG3 = EXAMPLES / "fmi3" / "FirstOrderLag.fmu"
ROBOT_WORDS = ("robot", "paper", "Pioneer", "DiffDrive", "README", "wheel", "path")


def test_build_fmu_lists_the_example_apart_from_the_shipped_fmus():
    assert (EXAMPLES / "fmus.txt").read_text().split() == ["FirstOrderLag"]
    assert "FirstOrderLag" not in (FMUS / "fmus.txt").read_text().split()
    ssp = zipfile.ZipFile(FMUS / "DiffDriveSystem.ssp").namelist()
    assert not any("FirstOrderLag" in n for n in ssp)


@pytest.mark.parametrize("fmu", [LAG, LAG3], ids=["fmi2", "fmi3"])
def test_the_example_fmu_carries_nothing_of_the_robot(fmu):
    z = zipfile.ZipFile(fmu)
    assert "model.png" not in z.namelist(), "no icon: the binding names none"
    xml = z.read("modelDescription.xml").decode()
    page = z.read("documentation/index.html").decode()
    for word in ROBOT_WORDS:
        assert word.lower() not in xml.lower(), word
        assert word.lower() not in page.lower(), word
    md = read_model_description(str(fmu))
    assert md.author == "fmi-glue example"
    assert sorted(u.name for u in md.unitDefinitions) == ["1/s", "s"]
    assert validate_fmu(str(fmu)) == []


@pytest.mark.parametrize("fmu", [LAG, LAG3], ids=["fmi2", "fmi3"])
@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_example_fmu_follows_the_closed_form_step_response(fmu, fmi_type):
    """y(t) = K u (1 - e^(-t/T)) + y_0 e^(-t/T), the lag's exact solution under a constant u:
    exact to rounding in Co-Simulation (each step is the closed form), to CVode's tolerance in
    Model Exchange."""
    T, K, u, y0 = 0.5, 2.0, 1.5, -0.25
    res = simulate_fmu(str(fmu), fmi_type=fmi_type, relative_tolerance=1e-10,
                       start_values={"T": T, "K": K, "u": u, "y_0": y0}, output_interval=0.01)
    t = res["time"]
    exact = K * u * (1 - np.exp(-t / T)) + y0 * np.exp(-t / T)
    error = np.max(np.abs(res["y"] - exact))
    assert t[-1] == 5.0 and error <= (1e-13 if fmi_type == "CoSimulation" else 1e-7), error


def test_the_example_fmu_refuses_a_nonpositive_time_constant(tmp_path):
    zipfile.ZipFile(LAG).extractall(tmp_path)  # fmpy leaves its own copy behind on an error
    messages = []
    with pytest.raises(Exception, match="ExitInitializationMode"):
        simulate_fmu(str(tmp_path), start_values={"T": 0.0},
                     logger=lambda *args: messages.append(args[-1]))
    assert any(b"T = 0 must be finite and > 0" in m for m in messages), messages


@pytest.mark.parametrize("case", ["co_simulation", "model_exchange"])
def test_the_generic_hostile_cases_leave_the_example_fmu_standing(case):
    cases.run(TESTS / "fmi2" / "fmi2_generic_cases.py", LAG, case)


@pytest.mark.parametrize("name", (FMUS / "fmus.txt").read_text().split())
@pytest.mark.parametrize("fmi", [2, 3])
def test_shipped_documentation_stands_alone_shows_the_icon_and_writes_numbers_plainly(name, fmi):
    fmu = FMUS / f"{name}.fmu" if fmi == 2 else FMUS / "fmi3" / f"{name}.fmu"
    z = zipfile.ZipFile(fmu)
    page = z.read("documentation/index.html").decode()
    assert "README" not in page and "../shared" not in page
    assert '<img src="../model.png"' in page and "model.png" in z.namelist()
    assert "tolerance 1e-10" in page, "the default experiment's tolerance as people write it"
    assert not re.search(r"0\.0000\d", page), "no long runs of zeros"


@pytest.mark.full
def test_the_books_two_steps_add_a_fifth_fmu(tmp_path):
    """The book's "Adding an FMU", done in a copy of the repository to a new FMU, Lag2: (1) a
    copy of the example's folder, fmu-src/fmus/first-order-lag/, renamed inside (its crate,
    its model, its page), (2) one registry line. Nothing outside the new folder but that line
    is edited; build-fmu then builds, checks and packs it, and fmpy validates and runs it."""
    import shutil
    from repo_copy import build_fmus, copy_repository, edited
    repo = tmp_path / "repo"
    before = copy_repository(repo)
    # (1) the folder, renamed inside
    folder = repo / "fmu-src/fmus/lag2"
    shutil.copytree(repo / "fmu-src/fmus/first-order-lag", folder)
    (folder / "docs/FirstOrderLag.html").rename(folder / "docs/Lag2.html")
    for f in folder.rglob("*"):
        if f.is_file() and f.suffix in (".rs", ".toml", ".html"):
            f.write_text(f.read_text().replace("FirstOrderLag", "Lag2")
                         .replace("first-order-lag", "lag2").replace("first_order_lag", "lag2")
                         .replace("first-order lag", "second lag"))
    # (2) the registry line
    registry = repo / "fmu-src/registry/Cargo.toml"
    text = registry.read_text()
    line = 'first-order-lag = { path = "../fmus/first-order-lag" }\n'
    assert line in text
    registry.write_text(text + 'lag2 = { path = "../fmus/lag2" }\n')
    assert edited(repo, before) == ["fmu-src/registry/Cargo.toml"]
    build_fmus(repo)
    examples = repo / "target" / "fmu" / "examples"
    assert (examples / "fmus.txt").read_text().split() == ["FirstOrderLag", "Lag2"]
    for fmu in (examples / "Lag2.fmu", examples / "fmi3" / "Lag2.fmu"):
        assert validate_fmu(str(fmu)) == []
        res = simulate_fmu(str(fmu), start_values={"T": 0.5})
        assert abs(res["y"][-1] - (1 - np.exp(-10))) < 1e-12
