"""A co-simulation master with fmpy's low-level API: DiffDrivePlant and
AdaptivePathController coupled at a fixed communication step (outputs to inputs, Jacobi:
both FMUs step from the values exchanged at the start of the step), against the monolithic
DiffDriveRobot. Writes out/cosim_<step>.csv and out/cosim.png. The same master drives the
FMI 3.0 FMUs of target/fmu/fmi3/ through fmpy's FMI 3.0 API (`fmi=3`, `--fmi 3`).

    python examples/cosim_master.py [--step 0.001] [--fmi 3]
"""
import argparse
import pathlib
import shutil
import tempfile

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMUS = ROOT / "target" / "fmu"
MEASURED = ["x", "y", "theta", "v", "omega"]
TORQUES = ["tau1", "tau2"]
RECORDED = ["e_y", "e_theta", "e_omega", "rho_hat", "a_hat", "u2", "beta_hat", "mu_hat"]


def fmu_path(name, fmi=2):
    """The built FMU of `name`: FMI 2.0 in target/fmu/, FMI 3.0 in target/fmu/fmi3/."""
    return str((FMUS if fmi == 2 else FMUS / "fmi3") / f"{name}.fmu")


class Slave:
    """One co-simulation FMU through fmpy's FMI 2.0 or FMI 3.0 API."""

    def __init__(self, name, fmi=2):
        path = fmu_path(name, fmi)
        self.fmi = fmi
        self.md = read_model_description(path)
        self.dir = extract(path, tempfile.mkdtemp())
        token = self.md.guid if fmi == 2 else self.md.instantiationToken
        cls = FMU2Slave if fmi == 2 else FMU3Slave
        self.fmu = cls(guid=token, unzipDirectory=self.dir,
                       modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu.instantiate()

    def get(self, names):
        refs = [self.vr[n] for n in names]
        return self.fmu.getReal(refs) if self.fmi == 2 else self.fmu.getFloat64(refs)

    def set(self, names, values):
        refs = [self.vr[n] for n in names]
        if self.fmi == 2:
            self.fmu.setReal(refs, list(values))
        else:
            self.fmu.setFloat64(refs, list(values))

    def initialize(self, stop):
        if self.fmi == 2:
            self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0, stopTime=stop)
        self.fmu.exitInitializationMode()

    def step(self, t, h):
        """One communication step; FMI 3.0: it must reach t + h with no flag raised."""
        if self.fmi == 2:
            self.fmu.doStep(t, h)
            return
        event, terminate, early, last = self.fmu.doStep(t, h)
        if event or terminate or early or last != t + h:
            raise RuntimeError(f"fmi3DoStep from {t}: {event} {terminate} {early} {last}")

    def set_start(self, start):
        """Those of the start values `start` this FMU has, each by its type."""
        for name, value in start.items():
            var = next((v for v in self.md.modelVariables if v.name == name), None)
            if var is None:
                continue
            if var.type == "Boolean":
                self.fmu.setBoolean([var.valueReference], [bool(value)])
            elif var.type == "Integer":
                self.fmu.setInteger([var.valueReference], [int(value)])
            elif var.type == "Int32":
                self.fmu.setInt32([var.valueReference], [int(value)])
            else:
                self.set([name], [float(value)])

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def simulate_coupled(step, stop=20.0, v_ref=None, start=None, fmi=2):
    """The coupled run; `v_ref(t)` optionally drives the controller's speed reference;
    `start` holds start values, each given to the FMUs that have it (c to the plant,
    adapt_coupling to the controller, ...); `fmi` picks the FMI 2.0 or 3.0 FMUs."""
    plant, ctrl = Slave("DiffDrivePlant", fmi), Slave("AdaptivePathController", fmi)
    for s in (plant, ctrl):
        s.set_start(start or {})
        s.initialize(stop)
    n = int(round(stop / step))
    rows = []
    for k in range(n + 1):
        t = k * step
        measured = plant.get(MEASURED)
        ctrl.set(MEASURED, measured)
        if v_ref is not None:
            ctrl.set(["v_ref"], [v_ref(t)])
        torques = ctrl.get(TORQUES)
        rows.append([t, *measured, *torques, *ctrl.get(RECORDED)])
        if k == n:
            break
        plant.set(TORQUES, torques)
        plant.step(t, step)
        ctrl.step(t, step)
    plant.close()
    ctrl.close()
    names = ["time", *MEASURED, *TORQUES, *RECORDED]
    table = np.array(rows)
    return {name: table[:, i] for i, name in enumerate(names)}


def simulate_monolithic(step, stop=20.0, start=None, fmi=2):
    return simulate_fmu(fmu_path("DiffDriveRobot", fmi), stop_time=stop, step_size=step,
                        output_interval=step, start_values=start or {})


def deviation(coupled, mono, names=("x", "y", "e_y", "e_theta")):
    """Max |difference| over the time points of `coupled` (a subset of `mono`'s grid)."""
    idx = np.searchsorted(mono["time"], coupled["time"] - 1e-9)
    return max(np.max(np.abs(coupled[n] - mono[n][idx])) for n in names)


def plot_against_monolithic(coupled, mono, label, path):
    """Trajectory and error coordinates of a coupled run over DiffDriveRobot's, and their
    difference, which the first two panels cannot show at small steps."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    axes[0].plot(mono["x"], mono["y"], label="DiffDriveRobot")
    axes[0].plot(coupled["x"], coupled["y"], "--", label=label)
    axes[0].set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="Trajectory")
    axes[0].legend(loc="center", fontsize=7)  # the path's empty centre
    for name, unit in (("e_y", "m"), ("e_theta", "rad"), ("e_omega", "rad/s")):
        axes[1].plot(mono["time"], mono[name], label=f"{name} [{unit}], monolithic")
        axes[1].plot(coupled["time"], coupled[name], "--", label=f"{name} [{unit}], coupled")
    axes[1].set(xlabel="t [s]", ylabel="error coordinate [m, rad, rad/s]",
                title="Error coordinates")
    axes[1].legend(loc="upper right", fontsize=7)
    idx = np.searchsorted(mono["time"], coupled["time"] - 1e-9)
    for name, unit in (("x", "m"), ("y", "m"), ("e_y", "m"), ("e_theta", "rad")):
        axes[2].plot(coupled["time"], coupled[name] - mono[name][idx], label=f"{name} [{unit}]")
    axes[2].set(xlabel="t [s]", ylabel="coupled - monolithic [m, rad]",
                title=f"Deviation (max {deviation(coupled, mono):.2e})")
    axes[2].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    axes[2].legend(loc="upper right", fontsize=7)
    for ax in axes:
        ax.grid(True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_example(simulate, stem, tool, doc, variants=None):
    """The command line of the masters: run the coupling, write the CSV and the plot against
    DiffDriveRobot with the same parameters, print the deviation. `variants` ({name: start
    values of DiffDriveRobot}) adds `--variant`: the coupled system of that name, compared
    with DiffDriveRobot at its parameters (like with like); `simulate(step, variant)`."""
    parser = argparse.ArgumentParser(description=doc,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--step", type=float, default=1e-3,
                        help="communication step [s] (default 0.001)")
    parser.add_argument("--out", default=str(ROOT / "out"), help="output folder (default out/)")
    if simulate is simulate_coupled:
        parser.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                            help="the FMUs' standard (default 2)")
    if variants:
        parser.add_argument("--variant", choices=sorted(variants),
                            help="another system of the archive, compared with DiffDriveRobot "
                                 "at the same parameters")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    fmi = getattr(args, "fmi", 2)
    variant = getattr(args, "variant", None)
    if variants:
        coupled = simulate(args.step, variant)
        start = variants[variant] if variant else {}
        stem = f"{stem}_{variant.removesuffix('.ssd')}" if variant else stem
    else:
        coupled = simulate(args.step, fmi=fmi) if fmi == 3 else simulate(args.step)
        start = {}
    mono = simulate_monolithic(args.step, start=start)
    names = list(coupled)
    csv = out / f"{stem}_{args.step:g}.csv"
    np.savetxt(csv, np.column_stack([coupled[n] for n in names]), delimiter=",",
               header=",".join(names), comments="")
    against = f"DiffDriveRobot{' at ' + str(start) if start else ''}"
    print(f"{tool} plant + controller at {args.step:g} s against {against}: "
          f"max deviation of x, y, e_y, e_theta {deviation(coupled, mono):.3e}")
    plot_against_monolithic(coupled, mono, f"plant + controller ({tool}), h = {args.step:g} s",
                            out / f"{stem}.png")
    print(f"wrote {csv} and {out / f'{stem}.png'}")


if __name__ == "__main__":
    run_example(simulate_coupled, "cosim", "fmpy", __doc__)
