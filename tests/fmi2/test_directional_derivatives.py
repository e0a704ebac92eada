"""fmi2GetDirectionalDerivative (FMI 2.0.5 section 2.1.9) on the built FMUs: exact partial
derivatives, checked against central differences of the FMUs' own values with Richardson
extrapolation (written in support/jacobians.py): after initialization of the derivatives and
outputs on the states and inputs (Model Exchange, at 20 states along the paper's run and where
it has converged, and Co-Simulation at a communication point), in Initialization Mode of the
initial unknowns on the parameters and inputs; and the calls the standard refuses."""
import ctypes

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi2 import fmi2Real, fmi2ValueReference

from fmi_helpers import Slave
from jacobians import ModelExchange, richardson, robot_run
from paths import FMUS

# relative to the largest entry of the unknown's row, above the differences' own rounding
# (about eps |f| / h at h = 1e-4 (1 + |x|))
AGREE, FLOOR = 1e-7, 1e-10

# the runs the Jacobians are compared along (each FMU takes the parameters it has)
CONFIGS = {
    "paper circle": {},
    "coupling, c = 0.05": {"adapt_coupling": True, "c": 0.05, "beta_hat_0": 0.02},
    "lane change": {"path_type": 2},
    "path file": {"path_type": 5, "path_file": "s-bend.xodr"},
}


def disagreement(exact, differences):
    """The largest |exact - difference| beyond FLOOR, relative to its row's largest entry."""
    row = np.max(np.abs(differences), axis=1, keepdims=True)
    return np.max(np.maximum(np.abs(exact - differences) - FLOOR, 0) / np.maximum(row, 1e-300))


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("name", ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"])
def test_the_jacobian_equals_richardson_differences_along_the_run(name, config):
    parameters = CONFIGS[config]
    if name == "DiffDrivePlant" and "path_type" in parameters:
        pytest.skip("the plant has no path")
    names = {v.name for v in read_model_description(FMUS / f"{name}.fmu").modelVariables}
    own = {k: v for k, v in parameters.items() if k in names}
    run = robot_run(parameters)
    m = ModelExchange(name, own)
    try:
        worst = 0.0
        for point in run:
            exact, differences = m.exact(point), m.differences(point, 1e-4)
            assert exact.shape == (len(m.unknowns), len(m.knowns()))
            worst = max(worst, disagreement(exact, differences))
            assert np.count_nonzero(exact) > exact.shape[1], "a Jacobian of zeros"
        assert worst <= AGREE, worst
    finally:
        m.close()


def test_the_robots_error_dynamics_are_not_trivially_zero_or_one():
    """A spot check by hand at the start: der(theta) = omega = r (phi1' - phi2') / b, so its
    derivatives on the wheel speeds are +-r/b exactly (eq. 5)."""
    m = ModelExchange("DiffDriveRobot")
    try:
        point = robot_run()[0]
        exact = m.exact(point)
        row = exact[m.unknowns.index("der(theta)")]
        r, b = 0.1, 0.5
        assert row[m.knowns().index("phi1_dot")] == pytest.approx(r / b, rel=1e-15)
        assert row[m.knowns().index("phi2_dot")] == pytest.approx(-r / b, rel=1e-15)
    finally:
        m.close()


def initial_values(name, parameters, unknowns):
    """The initial unknowns in Initialization Mode under `parameters`."""
    with Slave(FMUS / f"{name}.fmu") as s:
        s.fmu.setupExperiment(startTime=0.0)
        for k, value in parameters.items():
            set_value(s, k, value)
        s.fmu.enterInitializationMode()
        return np.array(s.fmu.getReal([s.vr[u] for u in unknowns]))


def set_value(s, name, value):
    v = s.var[name]
    {"Real": s.fmu.setReal, "Integer": s.fmu.setInteger, "Boolean": s.fmu.setBoolean,
     "String": s.fmu.setString}[v.type]([v.valueReference], [value])


@pytest.mark.parametrize("config", ["paper circle", "coupling, c = 0.05", "lane change",
                                    "narrow lane change", "figure-eight", "rounded rectangle",
                                    "path file"])
@pytest.mark.parametrize("name", ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"])
def test_initial_unknowns_follow_the_parameters_as_their_differences(name, config):
    """In Initialization Mode the knowns are the Real parameters and inputs: every one of
    them, the sizes of a chain's path among them (the robot starts on the chain's first
    straight, so nothing of it depends on them; the controller's measured pose projects
    anywhere on the chain, built then in dual numbers)."""
    parameters = {**CONFIGS, "figure-eight": {"path_type": 3},
                  "rounded rectangle": {"path_type": 4},
                  # narrow enough that the S's clothoid length is found by bisection
                  "narrow lane change": {"path_type": 2, "lane_width": 0.3}}[config]
    if "lane change" in config:
        # the controller's measured pose in the S (the robot starts at s = 0)
        parameters = {**parameters, "x": 12.0, "y": 0.1, "theta": 0.05}
    # 0 chooses a default there (m, the solver's own step): differences need both sides
    parameters = {**parameters, "m_nom": 9.5, "h_max": 1e-3}
    with Slave(FMUS / f"{name}.fmu") as s:
        parameters = {k: v for k, v in parameters.items()
                      if k in s.var and s.var[k].causality in ("parameter", "input")}
        if name == "DiffDrivePlant" and config not in ("paper circle", "coupling, c = 0.05"):
            pytest.skip("the plant has no path")
        unknowns = [u.variable.name for u in s.md.initialUnknowns if u.variable.type == "Real"]
        knowns = [v.name for v in s.md.modelVariables
                  if v.causality in ("parameter", "input") and v.type == "Real"]
        s.fmu.setupExperiment(startTime=0.0)
        for k, value in parameters.items():
            set_value(s, k, value)
        s.fmu.enterInitializationMode()
        start = dict(zip(knowns, s.fmu.getReal([s.vr[k] for k in knowns])))
        exact = np.array([s.fmu.getDirectionalDerivative([s.vr[u] for u in unknowns],
                                                         [s.vr[k]], [1.0]) for k in knowns]).T
    differences = np.array([
        richardson(lambda x, k=k: initial_values(name, {**parameters, **start, k: x}, unknowns),
                   start[k], 1e-4 * (1 + abs(start[k])))
        for k in knowns]).T
    assert disagreement(exact, differences) <= AGREE
    assert np.count_nonzero(exact) >= len(unknowns) // 2
    if name == "AdaptivePathController" and "lane change" in config:
        # the pose on the S's first clothoid: after the straight of path_length, of length
        # R pi / 6 (the width sets the middle straight), or where the width is too narrow
        # for that, of the length bisected for the width
        e_y = unknowns.index("e_y")
        sizes = ["path_length", "path_radius"] + (["lane_width"] if "narrow" in config else [])
        for size in sizes:
            assert exact[e_y, knowns.index(size)] != 0.0, size


def test_co_simulation_outputs_follow_the_input_at_a_communication_point():
    """Step Mode (CS): the outputs' derivatives on v_ref after a second of the paper's run
    equal the differences of the outputs under a changed v_ref at the same point."""
    with Slave(FMUS / "DiffDriveRobot.fmu") as s:
        s.initialize(stop=20.0)
        for k in range(100):
            s.fmu.doStep(k * 0.01, 0.01)
        outputs = [u.variable.name for u in s.md.outputs]
        vrs = [s.vr[o] for o in outputs]
        exact = np.array(s.fmu.getDirectionalDerivative(vrs, [s.vr["v_ref"]], [1.0]))

        def at(v_ref):
            s.fmu.setReal([s.vr["v_ref"]], [v_ref])
            return np.array(s.fmu.getReal(vrs))
        differences = richardson(at, 1.0, 1e-4)
        at(1.0)
        row = np.max(np.abs(differences))
        assert np.max(np.abs(exact - differences)) <= AGREE * row + FLOOR
        assert exact[outputs.index("u1")] != 0.0


def raw(s, unknowns, knowns, seed, out=None):
    """fmi2GetDirectionalDerivative through ctypes, NULL where an array is None: the status."""
    def array(kind, values):
        return None if values is None else (kind * len(values))(*values)
    n_u = len(unknowns) if unknowns is not None else 1
    n_k = len(knowns) if knowns is not None else 1
    out = (fmi2Real * n_u)() if out is None else out
    status = s.fmu.dll.fmi2GetDirectionalDerivative(
        s.fmu.component, array(fmi2ValueReference, unknowns), ctypes.c_size_t(n_u),
        array(fmi2ValueReference, knowns), ctypes.c_size_t(n_k), array(fmi2Real, seed),
        out)
    return status, out


@pytest.mark.parametrize("name", ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"])
def test_bad_calls_are_fmi2error_with_a_message_and_leave_the_instance_usable(name):
    with Slave(FMUS / f"{name}.fmu", logging_on=True) as s:
        output = s.md.outputs[-1].variable.name
        state = s.md.derivatives[0].variable.derivative.name
        fixed = next(v.name for v in s.md.modelVariables
                     if v.causality == "parameter" and v.variability == "fixed"
                     and v.type == "Real")
        integer = next((v.name for v in s.md.modelVariables if v.type == "Integer"), None)
        # before initialization no derivative is defined (section 3.2.3, 4.2.4)
        assert raw(s, [s.vr[output]], [s.vr[state]], [1.0])[0] == 3
        assert "not allowed in state" in s.recorder.text()
        s.initialize(stop=20.0)
        good = raw(s, [s.vr[output]], [s.vr[state]], [1.0])
        assert good[0] == 0 and np.isfinite(good[1][0])
        cases = [
            ([999], [s.vr[state]], [1.0], "unknown value reference 999"),
            ([s.vr[output]], [999], [1.0], "unknown value reference 999"),
            ([s.vr[output]], [s.vr[fixed]], [1.0], "is a fixed parameter"),
            ([s.vr[fixed]], [s.vr[state]], [1.0], "is neither an output nor a state derivative"),
            (None, [s.vr[state]], [1.0], "unknowns is NULL"),
            ([s.vr[output]], None, [1.0], "knowns is NULL"),
            ([s.vr[output]], [s.vr[state]], None, "seed is NULL"),
        ]
        if integer:
            cases.append(([s.vr[output]], [s.vr[integer]], [1.0], "is Integer, not Real"))
        for unknowns, knowns, seed, message in cases:
            before = len(s.recorder.messages)
            out = (fmi2Real * 1)(123.0)
            status, out = raw(s, unknowns, knowns, seed, out)
            assert status == 3, message
            assert out[0] == 123.0, "a refusal writes nothing"
            said = "\n".join(m[4] for m in s.recorder.messages[before:])
            assert message in said, said
            again = raw(s, [s.vr[output]], [s.vr[state]], [1.0])
            assert again[0] == 0 and again[1][0] == good[1][0], "the instance stays usable"
        s.fmu.doStep(0.0, 0.01)
        # nUnknown = 0 asks for nothing and is fine; NULL out with n = 0 too
        assert s.fmu.dll.fmi2GetDirectionalDerivative(s.fmu.component, None, 0, None, 0,
                                                      None, None) == 0


def test_the_flag_is_declared_in_both_interfaces():
    for name in ["DiffDriveRobot", "DiffDrivePlant", "AdaptivePathController"]:
        md = read_model_description(FMUS / f"{name}.fmu")
        assert md.coSimulation.providesDirectionalDerivative
        assert md.modelExchange.providesDirectionalDerivative
