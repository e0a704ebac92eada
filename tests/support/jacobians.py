"""Jacobians of the built FMUs two ways, for the tests of their directional derivatives: from
fmi2GetDirectionalDerivative, and from central differences of the FMU's own values with one
Richardson extrapolation (error O(h^4)), written here; and the operating points they are
compared at: states along the paper's run of DiffDriveRobot and where it has converged."""
import shutil
import tempfile
from ctypes import POINTER, c_double

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

from paths import FMUS

# the paper's run is sampled at t = 1, ..., 20 s, and converged at 60 s
TIMES = [float(t) for t in range(1, 21)] + [60.0]


def richardson(f, x, h):
    """df/dx at x: (4 D(h/2) - D(h)) / 3 with D the central difference."""
    d1 = (f(x + h) - f(x - h)) / (2 * h)
    d2 = (f(x + h / 2) - f(x - h / 2)) / h
    return (4 * d2 - d1) / 3


def robot_run(start_values=None):
    """Every Real variable of DiffDriveRobot (CS) at TIMES: {name: array}."""
    md = read_model_description(FMUS / "DiffDriveRobot.fmu")
    names = [v.name for v in md.modelVariables if v.type == "Real"]
    res = simulate_fmu(str(FMUS / "DiffDriveRobot.fmu"), stop_time=TIMES[-1], output_interval=1.0,
                       output=names, start_values=start_values or {})
    rows = [int(np.argmin(np.abs(res["time"] - t))) for t in TIMES]
    return [{n: float(res[n][r]) for n in names} for r in rows]


class ModelExchange:
    """One FMI 2.0 Model Exchange instance of FMU `name`, in continuous-time mode after
    `parameters` were set, whose states and inputs are set by name."""

    def __init__(self, name, parameters=None):
        path = FMUS / f"{name}.fmu"
        self.md = read_model_description(path)
        self.folder = extract(path, tempfile.mkdtemp())
        self.var = {v.name: v for v in self.md.modelVariables}
        self.fmu = FMU2Model(guid=self.md.guid, unzipDirectory=self.folder,
                             modelIdentifier=self.md.modelExchange.modelIdentifier,
                             instanceName="jacobian")
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in (parameters or {}).items():
            self.set(key, value)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.fmu.newDiscreteStates()
        self.fmu.enterContinuousTimeMode()
        self.states = [u.variable.derivative.name for u in self.md.derivatives]
        self.inputs = [v.name for v in self.md.modelVariables
                       if v.causality == "input" and v.type == "Real"]
        self.unknowns = [u.variable.name for u in self.md.derivatives + self.md.outputs]
        self.nx = len(self.states)

    def vr(self, name):
        return self.var[name].valueReference

    def set(self, name, value):
        v = self.var[name]
        {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
         "Boolean": self.fmu.setBoolean, "String": self.fmu.setString}[v.type](
            [v.valueReference], [value])

    def put(self, point):
        """Sets the states and inputs to their values in `point` (by name)."""
        x = np.ascontiguousarray([point[s] for s in self.states], dtype=float)
        self.fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), self.nx)
        for i in self.inputs:
            self.set(i, point[i])
        # accepted: the controller takes the side of the path's centre of curvature from here
        self.fmu.completedIntegratorStep()

    def knowns(self):
        return self.states + self.inputs

    def values(self, point):
        """The unknowns (derivatives, then outputs) at `point`."""
        self.put(point)
        dx = np.zeros(self.nx)
        self.fmu.getDerivatives(dx.ctypes.data_as(POINTER(c_double)), self.nx)
        outputs = self.fmu.getReal([self.vr(u) for u in self.unknowns[self.nx:]])
        return np.concatenate([dx, outputs])

    def exact(self, point):
        """The Jacobian of the unknowns on the knowns from the directional derivatives."""
        self.put(point)
        unknowns = [self.vr(u) for u in self.unknowns]
        return np.array([self.fmu.getDirectionalDerivative(unknowns, [self.vr(k)], [1.0])
                         for k in self.knowns()]).T

    def differences(self, point, rel=1e-3):
        """The same Jacobian by Richardson-extrapolated central differences."""
        columns = []
        for k in self.knowns():
            def f(value, k=k):
                return self.values({**point, k: value})
            columns.append(richardson(f, point[k], rel * (1 + abs(point[k]))))
        self.put(point)
        return np.array(columns).T

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.folder, ignore_errors=True)
