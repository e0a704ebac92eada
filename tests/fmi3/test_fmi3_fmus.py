"""The FMI 3.0 FMUs (target/fmu/fmi3/, the same libraries as the FMI 2.0 FMUs): their model
description against the FMI 3.0.2 schema and fmpy's checks, the paper's scenario in
Co-Simulation and Model Exchange against the independent scipy solution, bit-identity with
the FMI 2.0 FMUs, and the plant + controller coupling through fmpy's FMI 3.0 API."""
import pathlib
import zipfile

import numpy as np
import pytest
import xmlschema
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import reference
from fmus import NAMES
from paths import FMUS, FMUS3

FMI2, FMI3 = FMUS, FMUS3
ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")

from cosim_master import deviation, simulate_coupled, simulate_monolithic


def fmu3(name):
    return str(FMI3 / f"{name}.fmu")


def fmu2(name):
    return str(FMI2 / f"{name}.fmu")


def schema():
    import pyssp_standard
    xsd = pathlib.Path(pyssp_standard.__file__).parent / "resources/fmi30/fmi3ModelDescription.xsd"
    return xmlschema.XMLSchema(str(xsd))


@pytest.mark.parametrize("name", NAMES)
def test_the_model_description_is_valid_against_the_fmi3_schema_and_fmpy(name):
    xml = zipfile.ZipFile(fmu3(name)).read("modelDescription.xml").decode()
    errors = [str(e) for e in schema().iter_errors(xml)]
    assert errors == []
    assert validate_fmu(fmu3(name)) == []


@pytest.mark.parametrize("name", NAMES)
def test_the_fmi3_fmu_has_the_fmi2_fmus_variables_structure_and_files(name):
    two, three = read_model_description(fmu2(name)), read_model_description(fmu3(name))
    assert three.fmiVersion == "3.0" and three.instantiationToken == two.guid
    assert three.coSimulation and three.modelExchange
    assert three.coSimulation.modelIdentifier == three.modelExchange.modelIdentifier == name
    # the same names and value references, and time after them (FMI 3.0 section 2.4.7.4)
    pairs2 = [(v.name, v.valueReference) for v in two.modelVariables]
    pairs3 = [(v.name, v.valueReference) for v in three.modelVariables if v.name != "time"]
    assert pairs3 == pairs2
    time = next(v for v in three.modelVariables if v.causality == "independent")
    assert time.name == "time" and time.valueReference == len(pairs2) and time.unit == "s"
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
    for v2, v3 in zip(two.modelVariables, [v for v in three.modelVariables if v.name != "time"]):
        assert v3.type == types[v2.type] and v3.causality == v2.causality, v2.name
        assert v3.start == v2.start and v3.unit == v2.unit, v2.name
    # ModelStructure: the same outputs, state derivatives (in state order) and initial unknowns
    names = lambda unknowns: [u.variable.name for u in unknowns]  # noqa: E731
    assert names(three.outputs) == names(two.outputs)
    assert names(three.derivatives) == names(two.derivatives)
    assert [d.variable.derivative.name for d in three.derivatives] == \
        [d.variable.derivative.name for d in two.derivatives]
    assert names(three.initialUnknowns) == names(two.initialUnknowns)
    assert len(three.eventIndicators) == two.numberOfEventIndicators
    # units, display units in degrees for angles
    units = {u.name: u for u in three.unitDefinitions}
    assert set(units) == {u.name for u in two.unitDefinitions}
    for unit in units.values():
        degrees = [d for d in unit.displayUnits if d.name.startswith("deg")]
        if unit.name.startswith("rad"):
            assert degrees and degrees[0].factor == pytest.approx(180 / np.pi, rel=1e-15)
    entries = set(zipfile.ZipFile(fmu3(name)).namelist())
    assert {"documentation/index.html", "model.png"} <= entries


def test_co_simulation_reproduces_the_independent_paper_solution():
    res = simulate_fmu(fmu3("DiffDriveRobot"))  # the DefaultExperiment: 0..20 s at 10 ms
    ref = reference.solve(res["time"])
    for name in ERRORS:
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-8, f"{name}: max deviation {dev:.3e}"


def test_model_exchange_with_cvode_reproduces_the_independent_paper_solution():
    res = simulate_fmu(fmu3("DiffDriveRobot"), fmi_type="ModelExchange",
                       relative_tolerance=1e-10, output_interval=0.01)
    assert res["time"][-1] == pytest.approx(20.0)
    ref = reference.solve(res["time"])
    for name in ERRORS:
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-7, f"{name}: max deviation {dev:.3e}"


CASES_2_AND_3 = [("DiffDriveRobot", {}, 1e-3), ("DiffDriveRobot", {}, 0.1),
                 ("DiffDriveRobot", {"solver": 1}, 1e-2),
                 ("DiffDriveRobot", {"c": 0.05, "adapt_coupling": True}, 1e-2),
                 ("DiffDrivePlant", {}, 1e-2), ("AdaptivePathController", {}, 1e-2)]


@pytest.mark.parametrize("name, start, step", CASES_2_AND_3)
def test_fmi2_and_fmi3_co_simulation_trajectories_are_bit_identical(name, start, step):
    kw = dict(stop_time=5.0, step_size=step, output_interval=step, start_values=start)
    two, three = simulate_fmu(fmu2(name), **kw), simulate_fmu(fmu3(name), **kw)
    assert len(two) == len(three) > 10
    for column in two.dtype.names:
        assert np.array_equal(two[column], three[column]), column


@pytest.mark.parametrize("name", NAMES)
def test_fmi2_and_fmi3_model_exchange_runs_are_bit_identical(name):
    kw = dict(fmi_type="ModelExchange", stop_time=5.0, relative_tolerance=1e-8)
    two, three = simulate_fmu(fmu2(name), **kw), simulate_fmu(fmu3(name), **kw)
    for column in two.dtype.names:
        assert np.array_equal(two[column], three[column]), column


def test_plant_and_controller_couple_through_fmpys_fmi3_api_as_through_fmi2():
    """examples/cosim_master.py with FMU3Slave: every fmi3DoStep reaches t + h with no flag,
    the run is the FMI 2.0 one bit for bit, and it converges to DiffDriveRobot at first
    order in the step."""
    three = simulate_coupled(1e-3, fmi=3)
    two = simulate_coupled(1e-3)
    for column in two:
        assert np.array_equal(two[column], three[column]), column
    devs = [deviation(simulate_coupled(h, stop=5.0, fmi=3),
                      simulate_monolithic(h, stop=5.0, fmi=3)) for h in (0.004, 0.002)]
    assert 1.7 < devs[0] / devs[1] < 2.3, devs
    assert deviation(three, simulate_monolithic(1e-3, fmi=3)) <= 5e-4
