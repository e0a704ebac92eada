"""Every road of the corpus of real roads (tests/roads/README.md: CARLA's seven towns and
fourteen of esmini's roads, 1,448 roads written by other tools) on the built robot FMU, in
both standards: each one runs (ASAM's checker accepts them all), and the joints it warns of
are exactly those whose gap or kink an independent computation finds above 1e-9, of the
sizes it finds (the geometries' ends by scipy's quadrature, tests/support/path_reference.py,
not the FMU's series)."""
import gzip
import math
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

import path_reference as pr
from fmi_helpers import Slave
from paths import FMUS, FMUS3, ROOT

CORPUS = ROOT / "tests" / "roads"
FILES = sorted(CORPUS.glob("*/*.xodr.gz"))
WARNED = re.compile(r"road (\S+): the joint at s = \S+ m, before <\w+> at line \d+: a gap of "
                    r"(\S+) m and a kink of (\S+) rad")


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """The files unpacked, with the ids of their roads (by ElementTree)."""
    folder = tmp_path_factory.mktemp("roads")
    files = []
    for packed in FILES:
        path = folder / packed.name.removesuffix(".gz")
        path.write_bytes(gzip.decompress(packed.read_bytes()))
        files.append((path, [r.get("id") for r in ET.parse(path).getroot().iter("road")]))
    return files


def expected_joints(path):
    """{road id: sorted (gap, |kink|) of its joints above 1e-9 m or rad}, each geometry's end
    by quadrature from its own pose."""
    joints = {}
    for road in ET.parse(path).getroot().iter("road"):
        ends, found = [], []
        for g in road.find("planView").iter("geometry"):
            pose = tuple(float(g.get(k)) for k in ("x", "y", "hdg"))
            length, shape = float(g.get("length")), list(g)[0]
            number = lambda k: float(shape.get(k))
            if shape.tag == "paramPoly3":
                p_end = length if shape.get("pRange") == "arcLength" else 1.0
                cubic = pr.Cubic([number(k + "U") for k in "abcd"],
                                 [number(k + "V") for k in "abcd"], p_end)
                start, end = cubic.pose(pose, 0.0), cubic.pose(pose, cubic.length)
            else:
                k0, k1 = {"line": (0.0, 0.0),
                          "arc": (number("curvature"),) * 2 if shape.tag == "arc" else None,
                          "spiral": (number("curvStart"), number("curvEnd"))
                          if shape.tag == "spiral" else None}[shape.tag]
                start, end = pose, pr._advance(pose, (length, k0, k1), length)
            if ends:
                (x, y, h), (ex, ey, eh) = start, ends[-1]
                gap = math.hypot(x - ex, y - ey)
                kink = abs((h - eh + math.pi) % (2 * math.pi) - math.pi)
                if gap > 1e-9 or kink > 1e-9:
                    found.append((gap, kink))
            ends.append(end)
        joints[road.get("id")] = sorted(found)
    return joints


class Robot:
    """One robot instance of either standard, reset for each road: its warnings and refusals
    are what the logger received."""

    def __init__(self, fmi, tmp):
        self.fmi, self.messages = fmi, []
        fmu = str((FMUS if fmi == 2 else FMUS3) / "DiffDriveRobot.fmu")
        if fmi == 2:
            self.slave = Slave(fmu, logging_on=True)
            self.fmu, self.vr = self.slave.fmu, self.slave.vr
            self.slave.recorder.messages = self.messages
        else:
            md = read_model_description(fmu)
            self.vr = {v.name: v.valueReference for v in md.modelVariables}
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(fmu, str(tmp)),
                                 modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName="corpus")
            log = lambda _env, status, _category, message: self.messages.append(
                (None, None, status, None, message))
            self.fmu.instantiate(loggingOn=True, logMessage=log)

    def run(self, path, road):
        """Follows the road for 2 s from e_y = 0.1 m: (e_y, s) at the end, or a refusal."""
        f, vr = self.fmu, self.vr
        f.reset()
        self.messages.clear()
        if self.fmi == 2:
            f.setupExperiment(startTime=0.0)
            set_int, set_real, get = f.setInteger, f.setReal, f.getReal
        else:
            set_int, set_real, get = f.setInt32, f.setFloat64, f.getFloat64
        set_int([vr["path_type"]], [5])
        set_real([vr["e_y_0"]], [0.1])
        f.setString([vr["path_file"], vr["path_road"]], [str(path), road])
        if self.fmi == 2:
            f.enterInitializationMode()
        else:
            f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
        for k in range(20):
            f.doStep(0.1 * k, 0.1)
        return get([vr["e_y"], vr["s"]])

    def text(self, m):
        return m[4].decode() if isinstance(m[4], bytes) else m[4]

    def close(self):
        if self.fmi == 2:
            self.slave.__exit__()
        else:
            self.fmu.terminate()
            self.fmu.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_every_road_of_the_corpus_runs_and_warns_of_exactly_its_gaps_and_kinks(corpus, fmi,
                                                                             tmp_path):
    robot = Robot(fmi, tmp_path)
    ran, refused, warned, checked = 0, [], 0, 0
    try:
        for path, ids in corpus:
            expected = expected_joints(path)
            for road in ids:
                try:
                    e_y, s = robot.run(path, road)
                except FMICallException:
                    refused.append((path.name, road, [robot.text(m) for m in robot.messages]))
                    continue
                assert np.isfinite([e_y, s]).all() and abs(e_y) < 0.2 and s > 1.5, \
                    (path.name, road, e_y, s)
                ran += 1
                told = [WARNED.search(robot.text(m)) for m in robot.messages if m[2] == 1]
                told = sorted((float(w[2]), abs(float(w[3]))) for w in told if w)
                assert len(told) == len(expected[road]), (path.name, road, told,
                                                          expected[road])
                for (gap, kink), (g, k) in zip(told, expected[road]):
                    # printed to 4 digits; the FMU's ends from its series, within 1e-9
                    assert abs(gap - g) <= 5e-4 * g + 1e-9 and abs(kink - k) <= 5e-4 * k + 1e-9
                    assert gap <= 0.01 and kink <= 0.01
                    checked += 1
                warned += bool(told)
    finally:
        robot.close()
    assert refused == [], refused[:5]
    assert ran == sum(len(ids) for _, ids in corpus) == 1448
    assert warned > 350 and checked > 450, (warned, checked)  # 402 roads, 519 joints here
