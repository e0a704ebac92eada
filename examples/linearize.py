"""Linearizing the FMUs from their exact directional derivatives (fmpy, FMI 2.0 Model
Exchange, fmi2GetDirectionalDerivative): A, B, C, D of DiffDriveRobot about a state on the
converged run of the paper's circle, the error block and its eigenvalues, and DiffDrivePlant
about a straight run.

The converged robot is not at rest: it circles. The closed loop is equivariant under
rotations about the circle's centre (x, y and b turn, theta shifts) and shifts of s, and the
errors (e_y, e_theta, e_omega, rho_hat, v) are invariant, so with H = their rows of C and
L the rotation's generator, the error dynamics' Jacobian is G = H (A - omega L) H^+ at a
state moving as omega = theta' (the book: Derivatives and linearization).

Run: .venv/bin/python examples/linearize.py
"""
import argparse
import pathlib
import shutil
import tempfile
from ctypes import POINTER, c_double

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model

FMUS = pathlib.Path(__file__).resolve().parents[1] / "target" / "fmu"
# the error coordinates of the reduced model, outputs of DiffDriveRobot
ERRORS = ["e_y", "e_theta", "e_omega", "rho_hat", "v"]


class Linear:
    """A, B, C, D of an FMU (FMI 2.0 Model Exchange) at a state and input: the Jacobians of
    the state derivatives and outputs on the states (A, C) and inputs (B, D)."""

    def __init__(self, name, parameters, point=None):
        path = FMUS / f"{name}.fmu"
        md = read_model_description(path)
        folder = extract(path, tempfile.mkdtemp())
        try:
            var = {v.name: v for v in md.modelVariables}
            fmu = FMU2Model(guid=md.guid, unzipDirectory=folder,
                            modelIdentifier=md.modelExchange.modelIdentifier,
                            instanceName="linearize")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            for key, value in parameters.items():
                v = var[key]
                {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean,
                 "String": fmu.setString}[v.type]([v.valueReference], [value])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            fmu.newDiscreteStates()
            fmu.enterContinuousTimeMode()
            self.states = [u.variable.derivative.name for u in md.derivatives]
            self.derivatives = [u.variable.name for u in md.derivatives]
            self.inputs = [v.name for v in md.modelVariables
                           if v.causality == "input" and v.type == "Real"]
            self.outputs = [u.variable.name for u in md.outputs]
            if point is not None:
                x = np.array([point[s] for s in self.states])
                fmu.setContinuousStates(x.ctypes.data_as(POINTER(c_double)), len(x))
                for i in self.inputs:
                    fmu.setReal([var[i].valueReference], [point[i]])
                fmu.completedIntegratorStep()
            vr = {n: v.valueReference for n, v in var.items()}

            def jacobian(unknowns, knowns):
                refs = [vr[u] for u in unknowns]
                return np.array([fmu.getDirectionalDerivative(refs, [vr[k]], [1.0])
                                 for k in knowns]).reshape(len(knowns), len(unknowns)).T

            self.A = jacobian(self.derivatives, self.states)
            self.B = jacobian(self.derivatives, self.inputs)
            self.C = jacobian(self.outputs, self.states)
            self.D = jacobian(self.outputs, self.inputs)
            self.value = dict(zip(self.outputs + self.derivatives,
                                  fmu.getReal([vr[n] for n in self.outputs + self.derivatives])))
            fmu.terminate()
            fmu.freeInstance()
        finally:
            shutil.rmtree(folder, ignore_errors=True)


def converged_state(parameters, t=60.0):
    """DiffDriveRobot's state variables and input after t seconds of the run (Co-Simulation)."""
    md = read_model_description(FMUS / "DiffDriveRobot.fmu")
    names = [v.name for v in md.modelVariables if v.type == "Real"]
    res = simulate_fmu(str(FMUS / "DiffDriveRobot.fmu"), stop_time=t, output_interval=t / 10,
                       output=names, start_values=parameters)
    return {n: float(res[n][-1]) for n in names}


def robot(k1=2.0, t=60.0):
    """The robot linearized about its state after t s of the paper's run with gain k1: the
    matrices, the error block G (on ERRORS) and the operating point."""
    parameters = {"k1": k1}
    point = converged_state(parameters, t)
    lin = Linear("DiffDriveRobot", parameters, point)
    index = {s: k for k, s in enumerate(lin.states)}
    # the rotation's generator: (x, y) and (b_x, b_y) turn, theta shifts (no linear part)
    L = np.zeros((len(lin.states), len(lin.states)))
    for a, b in (("x", "y"), ("b_x", "b_y")):
        L[index[a], index[b]], L[index[b], index[a]] = -1.0, 1.0
    omega = lin.value["der(theta)"]
    H = np.array([lin.C[lin.outputs.index(e)] for e in ERRORS])
    G = H @ (lin.A - omega * L) @ np.linalg.pinv(H)
    return {"linear": lin, "G": G, "point": {e: lin.value[e] for e in ERRORS},
            "omega": omega, "k1": k1}


def plant(v0=1.0, c=0.05):
    """DiffDrivePlant about a straight run at v0 (zero torque, omega = 0)."""
    return Linear("DiffDrivePlant", {"v_0": v0, "omega_0": 0.0, "c": c,
                                     "tau1": 0.0, "tau2": 0.0})


def table(rows, header):
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    line = lambda r: "| " + " | ".join(str(x).ljust(w) for x, w in zip(r, widths)) + " |"
    print(line(header))
    print("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    for r in rows:
        print(line(r))


def main():
    np.set_printoptions(precision=6, suppress=True, linewidth=110)
    paper = robot(2.0)
    lin = paper["linear"]
    print(f"DiffDriveRobot about its state at t = 60 s (k1 = 2): A {lin.A.shape}, "
          f"B {lin.B.shape}, C {lin.C.shape}, D {lin.D.shape}")
    print("operating point:", {k: f"{v:.3e}" for k, v in paper["point"].items()},
          f"omega = {paper['omega']:.6f} rad/s")
    print("error block G on (e_y, e_theta, e_omega, rho_hat, v):")
    print(paper["G"])
    coefficients = np.poly(paper["G"])
    print("characteristic polynomial of G:", coefficients)
    # the outer loop's s^2 + k1 s + v^2 (double root -1 at k1 = 2, v = 1), the speed loop's
    # -k_v, the inner loop's -a rho_hat k2 and rho_hat's 0
    rows = []
    for k1 in (2.0, 3.0):
        r = paper if k1 == 2.0 else robot(k1)
        eig = np.sort_complex(np.linalg.eigvals(r["G"]))
        rows.append([f"k1 = {k1:g}", ", ".join(f"{e.real:.9f}" + (f"{e.imag:+.2e}j" if abs(e.imag) > 1e-9 else "") for e in eig)])
    table(rows, ["robot", "eigenvalues of the error block"])
    a, k2, k_v = 0.5 / (2 * 0.1 * 0.5), 2.0, 5.0
    print(f"\nreference: a = b / (2 r J) = {a}, -a rho_hat k2 = {-a * paper['point']['rho_hat'] * k2:.9f}, "
          f"-k_v = {-k_v}; s^2 + k1 s + v^2 at k1 = 2: -1 twice, at k1 = 3: "
          f"{(-3 + np.sqrt(5)) / 2:.9f}, {(-3 - np.sqrt(5)) / 2:.9f}")

    p = plant()
    print(f"\nDiffDrivePlant about a straight run at v = 1 m/s, c = 0.05 m: "
          f"A {p.A.shape}, B {p.B.shape}")
    print("A =\n", p.A)
    print("B =\n", p.B)
    eig = np.sort(np.linalg.eigvals(p.A).real)
    print("eigenvalues of A:", eig, f"(the yaw pole -m c v / J = {-9.0 * 0.05 * 1.0 / 0.5})")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
