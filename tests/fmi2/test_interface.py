"""The FMU's interface contract: fmpy validate, the variables scripts rely on, the model
description agreeing with the Rust accessors, and the importer's logger."""
import ctypes
import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from fmi_helpers import ENV_TOKEN, Slave

PARAMETERS = {"m": 9.0, "J": 0.5, "b": 0.5, "r": 0.1, "c": 0.0, "k1": 2.0, "k2": 2.0,
              "gamma_rho": 2.0, "a_hat_0": 1.0, "path_radius": 2.0, "e_y_0": 0.5,
              "e_theta_0": 0.2, "e_omega_0": 0.1, "gamma_beta": 10.0, "gamma_mu": 200.0,
              "beta_hat_0": 0.0, "mu_hat_0": 0.0, "m_nom": 0.0}
OUTPUTS = ["x", "y", "theta", "v", "omega", "e_y", "e_theta", "e_omega", "omega_d", "u1",
           "u2", "tau1", "tau2", "rho_hat", "a_hat", "beta_hat", "mu_hat"]
UNITS = {"m": "kg", "J": "kg.m2", "b": "m", "r": "m", "c": "m", "path_radius": "m",
         "e_y_0": "m", "e_theta_0": "rad", "e_omega_0": "rad/s", "v_ref": "m/s", "x": "m",
         "y": "m", "theta": "rad", "v": "m/s", "omega": "rad/s", "e_y": "m", "e_theta": "rad",
         "e_omega": "rad/s", "omega_d": "rad/s", "u1": "N.m", "u2": "N.m", "tau1": "N.m",
         "tau2": "N.m", "rho_hat": "kg.m2", "beta_hat": "kg.m", "mu_hat": "kg.m",
         "gamma_beta": "kg.s2", "gamma_mu": "kg.s2"}


def test_fmpy_validate_finds_no_problems(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_model_description_declares_the_paper_interface(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.coSimulation.modelIdentifier == "DiffDriveRobot"
    assert md.modelExchange.modelIdentifier == "DiffDriveRobot", "one library, both interfaces"
    assert not md.modelExchange.needsCompletedIntegratorStep
    assert [d.variable.derivative.name for d in md.derivatives] == [
        "x", "y", "theta", "phi1_dot", "phi2_dot", "rho_hat", "s", "b_x", "b_y", "beta_hat",
        "mu_hat"]
    de = md.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 20.0, 0.01)
    var = {v.name: v for v in md.modelVariables}
    for name, start in PARAMETERS.items():
        assert var[name].causality == "parameter", name
        assert float(var[name].start) == start, name
    assert var["v_ref"].causality == "input" and float(var["v_ref"].start) == 1.0
    adapt = var["adapt_coupling"]
    assert (adapt.type, adapt.causality, adapt.start) == ("Boolean", "parameter", "false")
    assert var["gamma_beta"].variability == var["gamma_mu"].variability == "tunable"
    assert [u.variable.name for u in md.outputs] == [n for n in var if var[n].causality == "output"]
    for name in OUTPUTS:
        assert var[name].causality == "output", name
    for name, unit in UNITS.items():
        assert var[name].unit == unit, name
    assert all(v.description for v in md.modelVariables)
    declared = {u.name for u in md.unitDefinitions}
    assert {v.unit for v in md.modelVariables if v.unit} <= declared


def test_capability_flags_are_only_the_implemented_ones(model_description):
    cs = model_description.coSimulation
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    assert cs.providesDirectionalDerivative, "exact, from dual numbers (test_directional_derivatives.py)"
    assert not cs.canInterpolateInputs
    assert not cs.canBeInstantiatedOnlyOncePerProcess


def test_every_start_value_in_the_xml_is_what_the_library_reports(fmu_path):
    """One source of truth: value references, types and start values of the XML are the
    ones the shared library's accessors use."""
    with Slave(fmu_path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        for v in s.md.modelVariables:
            if v.type == "Real":
                (got,) = s.fmu.getReal([v.valueReference])
                if v.start is not None:
                    assert got == float(v.start), v.name
                else:
                    assert math.isfinite(got), v.name
                with pytest.raises(FMICallException):
                    s.fmu.getInteger([v.valueReference])
            elif v.type == "Boolean":
                (got,) = s.fmu.getBoolean([v.valueReference])
                assert got == (v.start == "true"), v.name
                with pytest.raises(FMICallException):
                    s.fmu.getInteger([v.valueReference])
            elif v.type == "String":
                (got,) = s.fmu.getString([v.valueReference])
                assert got.decode() == (v.start or ""), v.name
                with pytest.raises(FMICallException):
                    s.fmu.getReal([v.valueReference])
            else:
                assert v.type == "Integer"
                (got,) = s.fmu.getInteger([v.valueReference])
                assert got == int(v.start), v.name
                with pytest.raises(FMICallException):
                    s.fmu.getReal([v.valueReference])
        unknown = max(v.valueReference for v in s.md.modelVariables) + 1
        with pytest.raises(FMICallException):
            s.fmu.getReal([unknown])
        assert "unknown value reference" in s.recorder.text()


def test_every_settable_variable_reads_back_what_was_set(fmu_path):
    with Slave(fmu_path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        for v in s.md.modelVariables:
            if v.causality in ("parameter", "input") and v.type == "Real":
                new = float(v.start) * 1.25 + 0.01
                s.fmu.setReal([v.valueReference], [new])
        s.fmu.enterInitializationMode()
        for v in s.md.modelVariables:
            if v.causality in ("parameter", "input") and v.type == "Real":
                assert s.fmu.getReal([v.valueReference])[0] == float(v.start) * 1.25 + 0.01


def test_initial_outputs_follow_the_set_parameters(fmu_path):
    """A Get after a Set sees the new value's effect (initial pose from e_y_0)."""
    with Slave(fmu_path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.setReal([s.vr["e_y_0"], s.vr["path_radius"]], [0.3, 4.0])
        s.fmu.enterInitializationMode()
        x, y, e_y = s.real("x", "y", "e_y")
        assert (x, y, e_y) == pytest.approx((3.7, 0.0, 0.3), abs=1e-15)


def test_outputs_are_not_settable(fmu_path):
    with Slave(fmu_path) as s:
        s.initialize()
        with pytest.raises(FMICallException):
            s.fmu.setReal([s.vr["x"]], [1.0])
        assert "x (Output" in s.recorder.text()
        s.fmu.doStep(0.0, 0.01)  # the refused Set changed nothing


def test_logger_receives_the_environment_and_the_copied_instance_name(fmu_path):
    name = ctypes.create_string_buffer(b"robot-under-test")
    with Slave(fmu_path, name="robot-under-test") as s:
        name.value = b"overwritten"
        s.initialize()
        with pytest.raises(FMICallException):
            s.fmu.setReal([s.vr["m"]], [1.0])  # fixed parameter after initialization
        env, instance, status, category, message = s.recorder.messages[-1]
        assert env == ENV_TOKEN
        assert instance == "robot-under-test"
        assert status == 3 and category == "logStatusError"
        assert message.startswith("fmi2SetReal:") and "m (Parameter, Fixed)" in message


def test_types_platform_and_version(fmu_path):
    with Slave(fmu_path) as s:
        assert s.fmu.getTypesPlatform() == "default"
        assert s.fmu.getVersion() == "2.0"


def test_nonphysical_parameter_is_refused_at_exit_initialization(fmu_path):
    with Slave(fmu_path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.setReal([s.vr["J"]], [-0.5])
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.exitInitializationMode()
        assert "J = -0.5 must be finite and > 0" in s.recorder.text()
        s.fmu.reset()  # the error state is left by fmi2Reset
        s.initialize()
        assert s.real("J") == [0.5]


def test_start_past_the_centre_of_curvature_is_an_error_not_nan(fmu_path):
    with Slave(fmu_path) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.setReal([s.vr["e_y_0"]], [2.0])
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.exitInitializationMode()
        assert "1 - c_r e_y" in s.recorder.text()
