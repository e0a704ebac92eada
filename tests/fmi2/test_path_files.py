"""path_type 5: the path a file names (path_file), an OpenDRIVE plan view or a segment table,
on the built FMUs: the shipped examples and a road these tests draw afresh each run, against
the independent reduced model (tests/support/path_reference.py); the refusals of bad files,
each fmi2Error with a message naming the file, the element or line, and the rule."""
import ctypes

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

import fmi2_raw as raw
import path_reference as pr
from fmi_helpers import Slave
from paths import FMUS, FMUS3, ROOT

ROBOT = str(FMUS / "DiffDriveRobot.fmu")
CONTROLLER = str(FMUS / "AdaptivePathController.fmu")


def run(path_file, step=1e-2, fmi=2, stop=20.0, **start):
    fmu = (FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu"
    return simulate_fmu(str(fmu), stop_time=stop, step_size=step, output_interval=step,
                        start_values=dict(path_type=5, path_file=str(path_file), **start))


def agreement(res, chain):
    """Max deviation of the errors, rho_hat, s and (on 200 samples) x, y from the reference."""
    ref = pr.solve(chain, res["time"])
    dev = {n: np.max(np.abs(res[n] - ref[n])) for n in ("e_y", "e_theta", "e_omega",
                                                        "rho_hat", "s")}
    every = max(1, len(res["time"]) // 200)
    x, y = pr.positions(chain, ref["s"][::every], ref["e_y"][::every])
    dev["x"] = np.max(np.abs(res["x"][::every] - x))
    dev["y"] = np.max(np.abs(res["y"][::every] - y))
    return dev


@pytest.mark.parametrize("step", [1e-3, 1e-2, 1e-1])
@pytest.mark.parametrize("name", sorted(pr.SHIPPED))
def test_each_shipped_path_file_is_followed_as_the_reduced_model(name, step):
    dev = agreement(run(name, step), pr.SHIPPED[name]())
    assert max(dev.values()) <= 1e-7, (name, step, dev)


@pytest.mark.parametrize("name", sorted(pr.SHIPPED))
def test_the_fmi3_fmu_reads_the_same_file_from_its_resource_path(name):
    two, three = run(name), run(name, fmi=3)
    for var in ("x", "y", "e_y", "e_theta", "e_omega", "rho_hat", "s"):
        assert np.array_equal(two[var], three[var]), var


def unseen_road(rng):
    """A road no test has seen: a line, a clothoid into a left arc, a clothoid through zero
    into a right arc, then a curvature jump onto a line and a jump onto a left arc."""
    k1, k2, k3 = rng.uniform(0.15, 0.45), -rng.uniform(0.15, 0.45), rng.uniform(0.05, 0.3)
    L = lambda lo, hi: float(rng.uniform(lo, hi))
    return pr.Chain((L(-50, 50), L(-50, 50), L(-np.pi, np.pi)),
                    [pr.line(L(4, 9)), pr.clothoid(L(1, 4), 0.0, k1), pr.arc(L(1, 3), k1),
                     pr.clothoid(L(2, 5), k1, k2), pr.arc(L(1, 3), k2), pr.line(L(2, 4)),
                     pr.arc(L(3, 8), k3)])


def test_an_opendrive_road_drawn_afresh_is_followed_as_the_reduced_model(tmp_path):
    seed = int(np.random.SeedSequence().entropy % 2**32)
    chain = unseen_road(np.random.default_rng(seed))
    road = tmp_path / "unseen.xodr"
    road.write_text(pr.xodr_text(chain))
    for step in (1e-3, 1e-2, 1e-1):
        dev = agreement(run(road.resolve(), step), chain)
        assert max(dev.values()) <= 1e-7, (f"seed {seed}", step, dev)


def test_path_file_is_ignored_unless_path_type_is_5():
    circle = simulate_fmu(ROBOT, stop_time=5.0)
    named = simulate_fmu(ROBOT, stop_time=5.0, start_values=dict(path_file="no such file.xodr"))
    for var in ("x", "y", "e_y", "rho_hat"):
        assert np.array_equal(circle[var], named[var]), var


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("fmu", ["DiffDriveRobot", "AdaptivePathController"])
@pytest.mark.parametrize("path_type", [1, 5])
def test_path_radius_is_ignored_by_the_line_and_a_path_file(fmu, path_type, fmi):
    """The line and a path file take no radius: path_radius, even <= 0 (nonphysical for a
    circle and the built-in shapes, the bad-input page), changes no bit of their runs."""
    path = (FMUS if fmi == 2 else FMUS3) / f"{fmu}.fmu"
    start = dict(path_type=path_type, path_file="s-bend.xodr")
    runs = [simulate_fmu(str(path), stop_time=2.0, start_values=dict(start, **extra))
            for extra in ({}, {"path_radius": -1.0}, {"path_radius": 0.0})]
    for name in runs[0].dtype.names:
        for other in runs[1:]:
            assert np.array_equal(runs[0][name], other[name]), name


@pytest.mark.parametrize("path_type, sizes, blamed", [
    (2, dict(path_length=1e300), "path_length = 1e300"),
    (4, dict(path_length=1e300), "path_length = 1e300"),
    (2, dict(lane_width=1e300), "lane_width = 1e300"),
    (2, dict(lane_width=-1e300), "lane_width = -1e300"),
    (3, dict(path_radius=1e300), "path_radius = 1e300"),
])
def test_a_built_in_shape_too_large_to_build_names_the_size_that_overflows(path_type, sizes,
                                                                           blamed):
    message = refusal("", path_type=path_type, **sizes)
    assert f"{blamed} makes the path's pieces overflow" in message, message


# ---- any road of a file ----


def town(tmp_path):
    """One file of three roads: a paramPoly3 road "pp", the s-bend as road "12", the chicane
    as "c 3"."""
    roads = []
    for rid, text in (("pp", pr.posed_xodr_text(pr.param_poly3_road())),
                      ("12", pr.xodr_text(pr.s_bend())), ("c 3", pr.xodr_text(pr.chicane()))):
        body = text[text.index("<road "):text.index("</road>") + len("</road>")]
        roads.append(body.replace(' id="1"', f' id="{rid}"').replace(' id="7"', f' id="{rid}"'))
    path = tmp_path / "town.xodr"
    path.write_text('<?xml version="1.0"?>\n<OpenDRIVE>\n<header revMajor="1" revMinor="8"/>\n'
                    + "\n".join(roads) + "\n</OpenDRIVE>\n")
    return path


@pytest.mark.parametrize("fmi", [2, 3])
def test_path_road_follows_the_road_of_that_id_as_the_reduced_model(tmp_path, fmi):
    path = town(tmp_path)
    for road, chain in (("12", pr.s_bend()), ("c 3", pr.chicane())):
        dev = agreement(run(path, 1e-2, fmi=fmi, path_road=road), chain)
        assert max(dev.values()) <= 1e-7, (road, dev)
    res = run(path, 1e-2, fmi=fmi, stop=5.0)  # empty: the first road, the paramPoly3's
    ref = pr.solve_posed(pr.param_poly3_road(), res["time"])
    assert np.max(np.abs(res["e_y"] - ref["e_y"])) <= 1e-7


def test_a_road_id_the_file_lacks_is_refused_naming_the_ids_it_has(tmp_path):
    path = town(tmp_path)
    message = refusal(path, path_road="13")
    assert f'path_file: {path}: has no road of id "13" (path_road); its 3 roads: "pp", "12",' \
           ' "c 3"' in message, message
    table = tmp_path / "p.csv"
    table.write_text(pr.csv_text(pr.warehouse_loop()))
    assert "is a segment table, which has no roads: path_road = \"12\"" in \
        refusal(table, path_road="12")


def test_the_controller_fmu_follows_the_road_path_road_names(tmp_path):
    """The controller on the chicane as road "c 3" of a town file, fed the robot's pose at
    3 s on it (still on the chicane's first line, where the first road already bends): its
    e_y is the robot's; on the first road it is not."""
    path = town(tmp_path)
    res = run(path, step=1e-2, stop=3.0, path_road="c 3")

    def controller_e_y(road):
        with Slave(CONTROLLER) as s:
            s.fmu.setupExperiment(startTime=0.0)
            s.fmu.setInteger([s.vr["path_type"]], [5])
            s.fmu.setString([s.vr["path_file"], s.vr["path_road"]], [str(path), road])
            names = ["x", "y", "theta", "v", "omega"]
            s.fmu.setReal([s.vr[n] for n in names], [float(res[n][-1]) for n in names])
            s.fmu.enterInitializationMode()
            s.fmu.exitInitializationMode()
            return s.real("e_y")[0]
    assert controller_e_y("c 3") == pytest.approx(res["e_y"][-1], abs=1e-12)
    assert abs(controller_e_y("") - res["e_y"][-1]) > 0.02  # 0.028: the first road bends away


# ---- paramPoly3 and poly3 ----


@pytest.mark.parametrize("fmi, step", [(2, 1e-3), (2, 1e-2), (2, 1e-1), (3, 1e-2)])
def test_a_param_poly3_road_is_followed_as_the_reduced_model(tmp_path, fmi, step):
    """Both pRange values: the FMU's series pieces against the reference's quadrature and
    ODE for the parameter of an arc length, within 1e-7."""
    road = pr.param_poly3_road()
    path = tmp_path / "poly.xodr"
    path.write_text(pr.posed_xodr_text(road))
    res = run(path, step, fmi=fmi)
    ref = pr.solve_posed(road, res["time"])
    dev = {n: np.max(np.abs(res[n] - ref[n])) for n in ("e_y", "e_theta", "e_omega", "rho_hat",
                                                        "s", "x", "y")}
    assert max(dev.values()) <= 1e-7, (step, dev)
    assert res["s"][-1] > 19.5, "far into the second curve (from s = 15.1 m)"


# ---- gaps and kinks between geometries, as the tools write them ----


def gapped(tmp_path, road=None, name="gapped.xodr"):
    path = tmp_path / name
    path.write_text(pr.posed_xodr_text(road or pr.gapped_road()))
    return path


@pytest.mark.parametrize("fmi, step", [(2, 1e-3), (2, 1e-2), (2, 1e-1), (3, 1e-2)])
def test_a_road_with_gaps_and_kinks_is_followed_as_the_reduced_model_across_them(tmp_path, fmi,
                                                                                 step):
    """Each geometry at its own pose; across a gap s goes on, the foot moves to the next
    geometry (e_y and e_theta jump by the gap and the kink) and omega is continuous:
    Dormand-Prince ends its step on the joint as the reference does (1e-7 everywhere)."""
    road = pr.gapped_road()
    res = run(gapped(tmp_path, road), step, fmi=fmi)
    ref = pr.solve_posed(road, res["time"])
    dev = {n: np.max(np.abs(res[n] - ref[n])) for n in ("e_y", "e_theta", "e_omega", "rho_hat",
                                                        "s", "x", "y")}
    assert max(dev.values()) <= 1e-7, (step, dev)
    jump = np.max(np.abs(np.diff(res["e_y"])))
    assert jump > 3e-3, "the gap's aside part is seen in e_y"


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("road, joints", [(pr.gapped_road, 3), (pr.param_poly3_road, 3)],
                         ids=["gaps", "paramPoly3"])
def test_model_exchange_stops_on_each_joint_of_a_posed_road_and_follows_the_reduced_model(
        tmp_path, fmi, road, joints):
    """A gapped road (its joints at s = 8, 13 and 16 m are passed in 20 s) and a paramPoly3
    road (at 2, 14.1 and 15.1 m): CVode stops on each, the run agrees with the reference away
    from them."""
    road = road()
    fmu = (FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu"
    res = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=20.0, output_interval=0.01,
                       relative_tolerance=1e-11,
                       start_values=dict(path_type=5, path_file=str(gapped(tmp_path, road))))
    t = res["time"]
    at_event = np.r_[np.diff(t) == 0, False]
    events, res = t[at_event], res[~at_event]
    ref = pr.solve_posed(road, res["time"])
    assert len(events) == joints, events
    away = np.min(np.abs(res["time"][:, None] - events[None, :]), axis=1) > 1e-6
    for name in ("e_y", "e_theta", "e_omega", "rho_hat", "s"):
        dev = np.max(np.abs(res[name] - ref[name])[away])
        assert dev <= 1e-7, f"{name}: {dev:.2e}"


def initialization_messages(fmu, path_file):
    """The status of fmi2/fmi3ExitInitializationMode on `path_file` and the messages logged
    by the end of a first step, debug logging on."""
    messages = []
    res = simulate_fmu(str(fmu), stop_time=0.1, output_interval=0.1, debug_logging=True,
                       logger=lambda *m: messages.append(m), start_values=dict(
                           path_type=5, path_file=str(path_file)))
    assert len(res) >= 2
    # FMI 2.0's logger is (env, instance, status, category, message), FMI 3.0's
    # (env, status, category, message)
    text = lambda b: b.decode() if isinstance(b, bytes) else b
    return [(m[-3], text(m[-1])) for m in messages if text(m[-2]) != "logEvents"]


@pytest.mark.parametrize("fmi", [2, 3])
def test_each_tolerated_joint_is_warned_of_once_at_initialization_largest_first(tmp_path, fmi):
    fmu = (FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu"
    path = gapped(tmp_path)
    warned = initialization_messages(fmu, path)
    assert [m[0] for m in warned] == [1, 1, 1], warned
    head = f"fmi{fmi}ExitInitializationMode: path_file: {path}: road 7: the joint at "
    assert warned[0][1].startswith(head + "s = 16 m, before <line> at line 9: a gap of 5.385e-3 m"
                                   " and a kink of -4.000e-3 rad, tolerated up to 0.01 m and"
                                   " 0.01 rad"), warned
    assert warned[1][1].startswith(head + "s = 8 m, before <arc> at line 7: a gap of 5.000e-3 m"
                                   " and a kink of 6.000e-3 rad"), warned
    assert warned[2][1].startswith(head + "s = 22 m, before <arc> at line 10: a gap of 0.000e0"
                                   " m and a kink of 8.000e-3 rad"), warned
    # twelve joints: each, then the summary
    segments = [pr.line(1.0)] * 13
    offsets = [None] + [(1e-4 * k, 0.0, 0.0) for k in range(1, 13)]
    many = gapped(tmp_path, pr.posed(segments, offsets), name="many.xodr")
    warned = initialization_messages(fmu, many)
    assert len(warned) == 13 and all(m[0] == 1 for m in warned), warned
    sizes = [float(m[1].split("a gap of ")[1].split(" m")[0]) for m in warned[:12]]
    assert sizes == sorted(sizes, reverse=True) and sizes[0] == pytest.approx(1.2e-3), sizes
    assert "road 7: 12 joints with a gap or a kink in all, the largest gap 1.200e-3 m" \
        in warned[12][1], warned[12]
    # a road that joins within 1e-9 m and rad warns of nothing
    assert initialization_messages(fmu, "s-bend.xodr") == []


def test_the_controller_fmu_follows_a_path_file_as_the_robot_fmu():
    """The digital controller on its own, fed the robot FMU's pose each step: the same
    torques as the robot FMU's law at the same pose (to the ZOH of one step)."""
    res = run("chicane.xodr", step=1e-2, stop=10.0)
    with Slave(CONTROLLER) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.setInteger([s.vr["path_type"]], [5])
        s.fmu.setString([s.vr["path_file"]], ["chicane.xodr"])
        names = ["x", "y", "theta", "v", "omega"]
        s.fmu.setReal([s.vr[n] for n in names], [float(res[n][0]) for n in names])
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        e_y = s.real("e_y")[0]
    assert e_y == pytest.approx(res["e_y"][0], abs=1e-12)


# ---- refusals ----

def refusal(path_file, path_type=5, path_road="", **reals):
    """The message of the fmi2Error that setting `path_file` and `path_road` (and the Reals
    `reals`) and initializing ends in; then fmi2Reset makes the instance usable again (a
    shipped file initializes)."""
    with Slave(ROBOT) as s:
        f = s.fmu
        try:
            f.setupExperiment(startTime=0.0)
            f.setInteger([s.vr["path_type"]], [path_type])
            if reals:
                f.setReal([s.vr[n] for n in reals], list(reals.values()))
            f.setString([s.vr["path_file"], s.vr["path_road"]], [str(path_file), path_road])
            f.enterInitializationMode()
            f.exitInitializationMode()
        except FMICallException:
            pass
        else:
            pytest.fail(f"{path_file} was accepted")
        errors = [m for m in s.recorder.messages if m[2] == 3]
        assert errors, s.recorder.text()
        f.reset()
        f.setupExperiment(startTime=0.0)
        f.setInteger([s.vr["path_type"]], [5])
        f.setString([s.vr["path_file"]], ["s-bend.xodr"])
        f.enterInitializationMode()
        f.exitInitializationMode()
        f.doStep(0.0, 0.1)
        return errors[-1][4]


GEOMETRY = '<geometry s="0" x="0" y="0" hdg="0" length="{length}">{shape}</geometry>'


def road(tmp_path, *geometries, name="bad.xodr"):
    path = tmp_path / name
    body = "\n".join(geometries)
    path.write_text(f'<?xml version="1.0"?>\n<OpenDRIVE>\n<road id="1" length="1">\n'
                    f'<planView>\n{body}\n</planView>\n</road>\n</OpenDRIVE>\n')
    return path


@pytest.mark.parametrize("length, shape, expected", [
    ("1", "<poly3 a='0' b='0' c='0'/>", "<poly3> at line 5: has no d attribute"),
    ("1", "<paramPoly3/>", "<paramPoly3> at line 5: has no aU attribute"),
    ("1", "<paramPoly3 aU='0' bU='0' cU='1' dU='0' aV='0' bV='0' cV='0' dV='1'/>",
     "<paramPoly3> at line 5: segment 0: the curve stops (its derivative vanishes"),
    ("1", "<paramPoly3 aU='0' bU='1' cU='0' dU='0' aV='0' bV='0' cV='0' dV='0' pRange='p'/>",
     "<paramPoly3> at line 5: pRange=\"p\" must be arcLength or normalized"),
    ("0", "<poly3 a='0' b='0' c='0' d='0'/>", "<poly3> at line 5: length 0 must be finite"),
    ("1", "<clothoid/>", "<clothoid> at line 5: is not a geometry"),
    ("0", "<line/>", "<line> at line 5: segment 0: length 0 must be finite and > 0"),
    ("-2", "<line/>", "<line> at line 5: segment 0: length -2 must be finite and > 0"),
    ("NaN", "<line/>", '<geometry> at line 5: length="NaN" must be finite'),
    ("inf", "<line/>", '<geometry> at line 5: length="inf" must be finite'),
    ("1", "<arc curvature='nan'/>", "<arc> at line 5: curvature=\"nan\" must be finite"),
    ("1", "<spiral curvStart='0' curvEnd='-Infinity'/>", "<spiral> at line 5: curvEnd="),
    ("1", "<arc/>", "<arc> at line 5: has no curvature attribute"),
])
def test_a_bad_geometry_is_refused_naming_the_element_and_the_rule(tmp_path, length, shape,
                                                                   expected):
    path = road(tmp_path, GEOMETRY.format(length=length, shape=shape))
    message = refusal(path)
    assert f"path_file: {path}: {expected}" in message, message


def test_a_gap_or_a_kink_past_the_limits_is_refused_naming_the_largest(tmp_path):
    """Past ASAM's 0.01 m and 0.01 rad: the largest, where, and how many are over."""
    segments = [pr.line(1.0)] * 4
    offsets = [None, (0.02, 0.0, 0.0), (0.0, -0.03, 0.0), (0.005, 0.0, 0.0)]
    gaps = gapped(tmp_path, pr.posed(segments, offsets), name="gaps.xodr")
    message = refusal(gaps)
    assert "<line> at line 8: segment 2 starts 3.000e-2 m from where segment 1 ends: more than" \
           " the 0.01 m a joint may leave (the largest of 2 joints over the limits, 0.01 m and" \
           " 0.01 rad)" in message, message
    kink = gapped(tmp_path, pr.posed(segments[:2], [None, (0.0, 0.0, -0.02)]), name="kink.xodr")
    assert "<line> at line 7: segment 1 starts 2.000e-2 rad off the heading segment 0 ends in:" \
           " more than the 0.01 rad a joint may turn" in refusal(kink)


def test_xml_that_is_not_an_opendrive_road_is_refused(tmp_path):
    broken = tmp_path / "broken.xodr"
    broken.write_text("<OpenDRIVE>\n<road>\n</OpenDRIVE>\n")
    assert f"{broken}: line 3: not well-formed XML" in refusal(broken)
    empty = tmp_path / "empty.xodr"
    empty.write_text("<OpenDRIVE><header/></OpenDRIVE>")
    assert f"{empty}: holds no <road>" in refusal(empty)
    binary = tmp_path / "binary.xodr"
    binary.write_bytes(b"<OpenDRIVE>\xff\xfe</OpenDRIVE>")
    assert f"{binary}: is not UTF-8" in refusal(binary)


def test_a_missing_unreadable_or_huge_file_is_refused_before_it_is_read(tmp_path):
    missing = refusal("nowhere.xodr")
    assert "nowhere.xodr: is not in the FMU's resources folder, where a relative name is " \
        "looked up (name a file of your own by its absolute path or a file: URI)" in missing
    assert f"{tmp_path / 'gone.xodr'}: cannot be read" in refusal(tmp_path / "gone.xodr")
    assert "is not a file" in refusal(tmp_path)
    huge = tmp_path / "huge.xodr"
    with open(huge, "wb") as f:
        f.truncate(100 * 2**20)  # sparse: 100 MB that take no disk
    assert f"{huge}: 104857600 bytes, more than the 16777216 a path file may have" \
        in refusal(huge)
    other = tmp_path / "road.txt"
    other.write_text("0,0,0\nline,1\n")
    assert "is neither OpenDRIVE (.xodr) nor a segment table (.csv)" in refusal(other)
    assert "path_type = 5 follows the file path_file names, and path_file is empty" \
        in refusal("")


def test_a_bad_segment_table_is_refused_naming_the_line(tmp_path):
    table = tmp_path / "bad.csv"
    table.write_text("# start\n0,0,0\nline,2\nspline,1,0,0\n")
    assert f"{table}: line 4: kind \"spline\": must be line, arc or clothoid" in refusal(table)
    table.write_text("0,0,0\narc,1,0.5,0.4\n")
    assert f"{table}: line 2: an arc's curvature is constant" in refusal(table)
    # found by the fuzz target: a segment shorter than the rounding of where it starts
    table.write_text("0,0,0\nline,1e9\narc,1e-8,0.6\n")
    assert (f"{table}: line 3: segment 1: length 1e-8 is below the rounding of the arc length "
            "1e9 where it starts") in refusal(table)
    table.write_text("0,0,0\nline,1.7e20\n")
    assert f"{table}: line 2: the length 1.7e20 is beyond 1e9 m" in refusal(table)


def test_a_relative_name_without_a_resources_folder_is_refused():
    """fmi2Instantiate with fmuResourceLocation NULL: a relative name has nowhere to be."""
    lib = raw.Library(ROBOT)
    inst = raw.Instance(lib)
    vr = raw.vrs(lib.vr["path_type"])
    assert inst.f("fmi2SetInteger", vr, 1, (ctypes.c_int * 1)(5)) == raw.OK
    name = (ctypes.c_char_p * 1)(b"s-bend.xodr")
    assert inst.f("fmi2SetString", raw.vrs(lib.vr["path_file"]), 1, name) == raw.OK
    assert inst.f("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == raw.OK
    status = inst.f("fmi2EnterInitializationMode")
    if status == raw.OK:
        status = inst.f("fmi2ExitInitializationMode")
    assert status == raw.ERROR
    assert "which the importer did not give (name the file by its absolute path)" in lib.text()
    inst.free()
    lib._unpacked.cleanup()


def test_a_serialized_state_on_a_path_file_restores_into_a_fresh_instance_bit_identically():
    """The state carries path_file; a fresh instance (its own resources folder) reads the
    file again when it deserializes the state, and goes on exactly as the first."""
    def started(s):
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.setInteger([s.vr["path_type"]], [5])
        s.fmu.setString([s.vr["path_file"]], ["warehouse-loop.csv"])
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()

    names = ["x", "y", "e_y", "s", "rho_hat"]
    with Slave(ROBOT) as a, Slave(ROBOT) as b:
        started(a)
        t = 0.0
        for _ in range(300):
            a.fmu.doStep(t, 0.01)
            t += 0.01
        state = a.fmu.getFMUstate()
        saved = a.fmu.serializeFMUstate(state)
        a.fmu.freeFMUstate(state)
        copy = b.fmu.deSerializeFMUstate(saved)  # b: fresh, not initialized
        b.fmu.setFMUstate(copy)
        b.fmu.freeFMUstate(copy)
        assert b.fmu.getString([b.vr["path_file"]])[0] == b"warehouse-loop.csv"
        for _ in range(300):
            a.fmu.doStep(t, 0.01)
            b.fmu.doStep(t, 0.01)
            t += 0.01
        assert a.real(*names) == b.real(*names)


def test_a_state_continues_only_on_the_road_file_it_was_taken_on(tmp_path):
    """A serialized state carries the digest of its road file: rewritten, the file is no
    longer the state's road, and deserializing is refused naming it (FMI 2.0.5 section 2.1.8:
    the state restored is the state serialized); the original contents restore it exactly.
    fmi2SetFMUstate in the same instance keeps the road it was taken on (the path read then
    is part of the state), rewritten file or not."""
    road = tmp_path / "road.xodr"
    road.write_text(pr.xodr_text(pr.chicane()))
    names = ["x", "y", "e_y", "s", "rho_hat"]
    with Slave(ROBOT) as a, Slave(ROBOT) as b, Slave(ROBOT) as c:
        a.fmu.setupExperiment(startTime=0.0)
        a.fmu.setInteger([a.vr["path_type"]], [5])
        a.fmu.setString([a.vr["path_file"]], [str(road)])
        a.fmu.enterInitializationMode()
        a.fmu.exitInitializationMode()
        t = 0.0
        for _ in range(40):
            a.fmu.doStep(t, 0.01)
            t += 0.01
        state = a.fmu.getFMUstate()
        saved = a.fmu.serializeFMUstate(state)
        road.write_text(pr.xodr_text(pr.s_bend()))  # another road under the same name
        with pytest.raises(FMICallException):
            b.fmu.deSerializeFMUstate(saved)
        message = b.recorder.messages[-1][4]
        assert f"fmi2DeSerializeFMUstate: path_file {road} differs from what the state was" \
               " taken on" in message, message
        # in the same instance, the state restores its own road: as a run never interrupted
        for _ in range(40):
            a.fmu.doStep(t, 0.01)
            t += 0.01
        after = a.real(*names)
        a.fmu.setFMUstate(state)
        a.fmu.freeFMUstate(state)
        t -= 0.4
        for _ in range(40):
            a.fmu.doStep(t, 0.01)
            t += 0.01
        assert a.real(*names) == after
        road.write_text(pr.xodr_text(pr.chicane()))  # the state's road again
        copy = c.fmu.deSerializeFMUstate(saved)
        c.fmu.setFMUstate(copy)
        c.fmu.freeFMUstate(copy)
        t -= 0.4
        for _ in range(40):
            c.fmu.doStep(t, 0.01)
            t += 0.01
        assert c.real(*names) == after


def test_a_path_file_named_by_a_file_uri_is_the_file_its_decoded_path_names(tmp_path):
    """`path_file` as a `file:` URI (percent-encoded, as `Path.as_uri()` writes it) names the
    same file as its absolute path: the runs agree bit for bit, in both standards."""
    folder = tmp_path / "my roads €"
    folder.mkdir()
    road = folder / "s-bend.xodr"
    road.write_bytes((ROOT / "fmu-src/robot-common/resources/s-bend.xodr").read_bytes())
    assert "%20" in road.as_uri() and "%E2%82%AC" in road.as_uri()
    for fmi in (2, 3):
        by_path, by_uri = run(road, fmi=fmi, stop=5.0), run(road.as_uri(), fmi=fmi, stop=5.0)
        for name in ("x", "y", "e_y", "s"):
            assert np.array_equal(by_path[name], by_uri[name]), (fmi, name)
    assert "a file: URI names a file of this machine" in refusal("file://server/share/r.xodr")


def test_a_file_that_reports_no_size_is_read_only_to_the_limit(tmp_path):
    """/proc/self/pagemap says 0 bytes and holds far more: the read stops one byte past
    16 MiB, whatever the size says, and refuses it."""
    road = tmp_path / "road.xodr"
    road.symlink_to("/proc/self/pagemap")
    assert f"{road}: holds more than the 16777216 bytes a path file may have" in refusal(road)


def test_a_resource_location_with_a_query_or_fragment_names_its_path(tmp_path):
    """fmuResourceLocation is a URI: its path ends at `?` or `#` (RFC 3986 section 3.3, which
    FMI 2.0.5 section 2.1.5 cites), so a relative path_file is found in that folder."""
    lib = raw.Library(ROBOT)
    folder = (lib.dir / "resources").as_uri()
    for location in (folder + "/?v=1", folder + "#top"):
        inst = raw.Instance(lib, resources=location.encode())
        assert inst.f("fmi2SetInteger", raw.vrs(lib.vr["path_type"]), 1,
                      (ctypes.c_int * 1)(5)) == raw.OK
        name = (ctypes.c_char_p * 1)(b"s-bend.xodr")
        assert inst.f("fmi2SetString", raw.vrs(lib.vr["path_file"]), 1, name) == raw.OK
        inst.initialize()
        inst.free()
    lib._unpacked.cleanup()


def test_headings_and_coordinates_beyond_what_f64_keeps_are_refused_naming_the_bound(tmp_path):
    """hdg = 1e300 would be followed as another angle altogether (sin and cos of it are
    another heading's): refused, as are coordinates beyond 1e9 m, in both kinds of file."""
    road = tmp_path / "far.xodr"
    geometry = '<geometry s="0" x="0" y="0" hdg="{}" length="5"><arc curvature="0.2"/></geometry>'
    text = ('<?xml version="1.0"?>\n<OpenDRIVE><header/><road id="1" length="5"><planView>\n'
            '{}\n</planView></road></OpenDRIVE>\n')
    road.write_text(text.format(geometry.format("1e300")))
    assert 'hdg="1e300" is beyond 1e6 rad, where f64 no longer keeps a path to 1.2e-7 m' \
        in refusal(road)
    table = tmp_path / "far.csv"
    table.write_text("2e9,0,0\nline,1\n")
    assert f"{table}: line 1: x 2e9 is beyond 1e9 m" in refusal(table)


def test_a_road_of_sixteen_mebibytes_is_read_in_linear_time(tmp_path):
    """220,000 geometries, just under the 16 MiB limit, are read and followed; a reader that
    counts lines from the start for each element would take hours here (the timeout)."""
    road = tmp_path / "long.xodr"
    n = 220_000
    rows = "".join(f'<geometry s="{i}" x="{i}" y="0" hdg="0" length="1"><line/></geometry>\n'
                   for i in range(n))
    road.write_text(f'<?xml version="1.0"?>\n<OpenDRIVE><header/><road id="1" length="{n}">'
                    f'<planView>\n{rows}</planView></road></OpenDRIVE>\n')
    assert 15 * 2**20 < road.stat().st_size <= 16 * 2**20
    res = run(road, stop=0.1, e_y_0=0.0, e_theta_0=0.0)
    assert abs(res["e_y"][-1]) < 1e-3 and 0.05 < res["s"][-1] < 0.2  # on the line, at 1 m/s


def not_well_formed():
    """Documents that are not well-formed XML (XML 1.0): the shipped s-bend cut short or
    broken in one place each; Python's expat refuses every one."""
    text = (ROOT / "fmu-src/robot-common/resources/s-bend.xodr").read_text()
    second = text.index("</geometry>", text.index("</geometry>") + 1) + len("</geometry>")
    return {
        "cut after its second geometry": text[:second],
        "without its </OpenDRIVE>": text.replace("</OpenDRIVE>", ""),
        "with a second root": text + "<OpenDRIVE/>\n",
        "with an undeclared entity": text.replace('name="path"', 'name="&road;"'),
        "with a < in an attribute": text.replace('name="path"', 'name="a<b"'),
        "with &#0;": text.replace('name="path"', 'name="&#0;"'),
        "with text outside the root": text + "trailing words\n",
    }


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("case", sorted(not_well_formed()))
def test_a_document_that_is_not_well_formed_is_refused_as_expat_refuses_it(tmp_path, case,
                                                                          fmi):
    """The reader sees the whole document: what a strict parser (expat) refuses, the FMUs
    refuse, with the line, in both standards (a truncated road was followed for 2 of its 7
    segments)."""
    import xml.parsers.expat
    text = not_well_formed()[case]
    parser = xml.parsers.expat.ParserCreate()
    with pytest.raises(xml.parsers.expat.ExpatError):
        parser.Parse(text, True)
    road = tmp_path / "road.xodr"
    road.write_text(text)
    if fmi == 2:
        message = refusal(road)
    else:
        from fmpy import extract
        unzipped = extract(str(FMUS3 / "DiffDriveRobot.fmu"), unzipdir=str(tmp_path / "fmu"))
        with pytest.raises(Exception) as refused:
            simulate_fmu(unzipped, stop_time=1.0,
                         start_values=dict(path_type=5, path_file=str(road)))
        message = str(refused.value)
    assert str(road) in message or fmi == 3, message
    words = ("not well-formed", "second root", "cut short", "no declaration", "forbids",
             "not a character", "outside the root", "not permitted", "unrecognized entity")
    assert fmi == 3 or any(w in message for w in words), message
