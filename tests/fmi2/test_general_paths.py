"""The built-in paths of lines, arcs and clothoids (path_type 2 lane change, 3 figure-eight, 4
rounded rectangle) on the built FMUs, FMI 2.0 and 3.0, against the independent reduced
model with s as a state and quadrature geometry (tests/support/path_reference.py)."""
import numpy as np
import pytest
from fmpy import simulate_fmu

import path_reference as pr
import reference
from cosim_master import deviation, simulate_coupled, simulate_monolithic
from paths import FMUS, FMUS3

SHAPES = {2: "lane change", 3: "figure-eight", 4: "rounded rectangle"}
TRUE_A = reference.PAPER["b"] / (2 * reference.PAPER["r"] * reference.PAPER["J"])


def run(path_type, step, fmi=2, stop=20.0, **start):
    fmu = (FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu"
    return simulate_fmu(str(fmu), stop_time=stop, step_size=step, output_interval=step,
                        start_values=dict(path_type=path_type, **start))


@pytest.fixture(scope="module")
def chains():
    return {k: pr.SHAPES[k]() for k in SHAPES}


@pytest.mark.parametrize("step", [1e-3, 1e-2, 1e-1])
@pytest.mark.parametrize("path_type", SHAPES)
def test_each_built_in_path_follows_the_reduced_model_with_s_as_a_state(chains, path_type,
                                                                       step):
    chain = chains[path_type]
    res = run(path_type, step)
    ref = pr.solve(chain, res["time"])
    for name in ("e_y", "e_theta", "e_omega", "rho_hat", "s"):
        dev = np.max(np.abs(res[name] - ref[name]))
        assert dev <= 1e-7, f"{SHAPES[path_type]}, {name}: {dev:.2e} at step {step}"
    every = max(1, len(res["time"]) // 200)
    x, y = pr.positions(chain, ref["s"][::every], ref["e_y"][::every])
    for name, want in (("x", x), ("y", y)):
        dev = np.max(np.abs(res[name][::every] - want))
        assert dev <= 1e-7, f"{SHAPES[path_type]}, {name}: {dev:.2e} at step {step}"


@pytest.mark.parametrize("path_type", SHAPES)
def test_the_fmi3_fmu_follows_each_built_in_path_as_the_fmi2_fmu(path_type):
    two, three = run(path_type, 1e-2), run(path_type, 1e-2, fmi=3)
    for name in ("x", "y", "e_y", "e_theta", "e_omega", "rho_hat", "s"):
        assert np.array_equal(two[name], three[name]), name


@pytest.mark.parametrize("path_type", SHAPES)
def test_the_projection_is_the_nearest_point_of_the_branch_followed(chains, path_type):
    chain = chains[path_type]
    res = run(path_type, 1e-2, stop=30.0)
    for k in range(0, len(res["time"]), 15):
        nearest = pr.nearest_distance(chain, res["x"][k], res["y"][k], res["s"][k])
        assert abs(abs(res["e_y"][k]) - nearest) <= 1e-9, (res["time"][k], res["e_y"][k],
                                                           nearest)


def test_the_figure_eight_crossing_moves_neither_s_nor_e_y(chains):
    """The robot passes the crossing twice (the middle of the fifth segment, then the
    start again); s grows at s' <= v / (1 - c_r e_y) and e_y at |e_y'| <= v, no jump."""
    chain = chains[3]
    step = 1e-3
    res = run(3, step, stop=30.0, a_hat_0=TRUE_A)
    crossing = 0.5 * (chain.joints()[3] + chain.joints()[4])
    assert res["s"][-1] > chain.length > crossing, "both passes of the crossing are in the run"
    ds, dey = np.diff(res["s"]), np.abs(np.diff(res["e_y"]))
    assert np.min(ds) > 0 and np.max(ds) <= 1.01 * step / (1 - 0.5 * 0.6)
    assert np.max(dey) <= 1.01 * step
    # near each pass the robot is on the path, and the branch is the one being followed
    for s_cross in (crossing, chain.length):
        k = np.argmin(np.abs(res["s"] - s_cross))
        assert np.hypot(res["x"][k], res["y"][k]) < 1e-2 and abs(res["e_y"][k]) < 1e-2


@pytest.mark.parametrize("path_type", SHAPES)
def test_the_steady_lateral_error_is_below_a_millimetre_after_15_s_on_every_g2_path(path_type):
    """With the paper's gains and the estimate started at the true a = b / (2 r J). From
    the paper's a_hat(0) = 1, five times too small, rho_hat adapts only while the path
    excites it, and each curvature change moves e_omega by about (a rho_hat - 1) omega_d' /
    (a rho_hat k2): the book's "Paths" gives those figures."""
    res = run(path_type, 1e-2, stop=30.0, a_hat_0=TRUE_A)
    late = np.abs(res["e_y"][res["time"] >= 15.0])
    assert np.max(late) < 1e-3, f"{SHAPES[path_type]}: {np.max(late):.2e}"


@pytest.mark.parametrize("path_type", SHAPES)
def test_the_controller_fmu_on_the_plant_fmu_follows_each_path_as_the_robot_fmu(chains,
                                                                              path_type):
    """AdaptivePathController projects the measured pose on the same chain from its own
    tracked s. The plant starts at the pose of the paper's errors at s = 0."""
    p = reference.PAPER
    x0, y0, th0 = chains[path_type].pose(0.0)
    # on a line at s = 0, omega_d(0) = -e_y v - k1 e_theta (eq. 22 with c_r = 0)
    start = dict(path_type=path_type, x_0=x0 - p["e_y0"] * np.sin(th0),
                 y_0=y0 + p["e_y0"] * np.cos(th0), theta_0=th0 + p["e_theta0"],
                 omega_0=-p["e_y0"] * p["v"] - p["k1"] * p["e_theta0"] + p["e_omega0"])
    coupled = simulate_coupled(1e-3, stop=20.0, start=start)
    mono = simulate_monolithic(1e-3, stop=20.0, start=dict(path_type=path_type))
    dev = deviation(coupled, mono)
    assert dev < 5e-4, f"{SHAPES[path_type]}: {dev:.2e}"  # 1.2e-4 measured, the start's


ME_CASES = [(k, {}) for k in SHAPES] + [(5, {"path_file": n}) for n in sorted(pr.SHIPPED)]


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("path_type, start", ME_CASES, ids=lambda c: str(c))
def test_model_exchange_restarts_on_each_joint_and_follows_the_reduced_model(path_type, start,
                                                                             fmi):
    """joint_switch changes sign at each joint: CVode (fmpy, rtol 1e-11) stops there, the
    FMU's event iteration goes on, and the run agrees with the reference to 1e-7 (away from
    the event instants, where e_omega jumps with a jump of the curvature)."""
    chain = pr.SHIPPED[start["path_file"]]() if start else pr.SHAPES[path_type]()
    fmu = (FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu"
    res = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=20.0,
                       output_interval=0.01, relative_tolerance=1e-11,
                       start_values=dict(path_type=path_type, **start))
    t = res["time"]
    at_event = np.r_[np.diff(t) == 0, False]
    events = t[at_event]
    res = res[~at_event]
    ref = pr.solve(chain, res["time"])
    # every joint the projection passed, once (a closed chain's repeat each turn)
    turns = np.arange(0, int(ref["s"][-1] // chain.length) + 1) if chain.closed else [0]
    joints = sorted(j + n * chain.length for n in turns
                    for j in [*chain.joints()] + ([chain.length] if chain.closed else []))
    passed = [j for j in joints if 0 < j < ref["s"][-1]]
    assert len(events) == len(passed), (events, passed)
    away = np.min(np.abs(res["time"][:, None] - events[None, :]), axis=1) > 1e-6 \
        if len(events) else np.ones(len(res["time"]), bool)
    for name in ("e_y", "e_theta", "e_omega", "rho_hat", "s"):
        dev = np.max(np.abs(res[name] - ref[name])[away])
        assert dev <= 1e-7, f"{path_type} {start}, {name}: {dev:.2e}"
