"""The paper's Section 5 scenario through fmpy: DiffDriveRobot follows the circle of radius
2 m at 1 m/s from e_y(0) = 0.5 m, e_theta(0) = 0.2 rad, e_omega(0) = 0.1 rad/s with
a_hat(0) = 1 against the true a = 5.

Writes out/paper_scenario.csv and PNG plots like the paper's Fig. 3 (error coordinates,
fig3_errors.png) and Fig. 4 (control u2, fig4_u2.png), plus the x-y trajectory over the path
(trajectory.png) and the estimate a_hat (a_hat.png). With --c the centre of mass sits c ahead
of the axle; --adapt-coupling runs the coupling-adaptive law (the book's "Beyond the paper")
beside the paper's, in every plot, and its estimates. Each variant's files carry its name:
--c 0.1 --adapt-coupling writes paper_scenario_c0.1.csv (the paper's law),
paper_scenario_c0.1_coupling.csv (the coupling-adaptive law) and fig3_errors_c0.1_coupling.png
etc. (both laws). With --path the robot follows another path from the same start errors
at s = 0: a built-in one (lane-change, figure-eight, rectangle: path_type 2, 3, 4) or the
file FILE names (path_type 5: OpenDRIVE .xodr or a segment table .csv; a file name that is
not found here is looked up in the FMU's resources/, which ships s-bend.xodr, chicane.xodr
and warehouse-loop.csv); the trajectory is drawn over the path the projection R traced,
and the files carry the path's name (paper_scenario_figure-eight.csv, ...).

    python examples/paper_scenario.py [--c 0.1] [--adapt-coupling] [--path PATH] [--out out]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402
from fmpy.util import write_csv  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAPER, COUPLING = "paper's law", "coupling-adaptive"
M, B, R = 9.0, 0.5, 0.1


BUILT_IN = {"lane-change": 2, "figure-eight": 3, "rectangle": 4}


def path_values(path):
    """The start values of --path: a built-in path's type, or a file's."""
    if path is None:
        return {}
    if path in BUILT_IN:
        return {"path_type": BUILT_IN[path]}
    local = pathlib.Path(path)
    return {"path_type": 5, "path_file": str(local.resolve()) if local.exists() else path}


def traced_path(res):
    """The points R the projection passed: P moved back by e_y along the left normal of the
    path heading theta - e_theta (eq. 17 with e_x = 0)."""
    theta_r = res["theta"] - res["e_theta"]
    return res["x"] + res["e_y"] * np.sin(theta_r), res["y"] - res["e_y"] * np.cos(theta_r)


def plot(runs, c, out, suffix="", circle=True):
    fig, axes = plt.subplots(1, len(runs), figsize=(7 * len(runs), 4), sharey=True,
                             squeeze=False)
    for ax, (law, res) in zip(axes[0], runs.items()):
        for name, label in (("e_y", "$e_y$ [m]"), ("e_theta", r"$e_\theta$ [rad]"),
                            ("e_omega", r"$e_\omega$ [rad/s]")):
            ax.plot(res["time"], res[name], label=label)
        ax.set(xlabel="t [s]", ylabel="error coordinate [m, rad, rad/s]",
               title=f"Fig. 3: state coordinates, {law}, c = {c:g} m")
        ax.grid(True)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / f"fig3_errors{suffix}.png", dpi=120)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for k, (law, res) in enumerate(runs.items()):
        ax.plot(res["time"], res["u2"], color=f"C{3 + k}", label=law)
    ax.set(xlabel="t [s]", ylabel="$u_2$ [N.m]", title="Fig. 4: control input $u_2$")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / f"fig4_u2{suffix}.png", dpi=120)

    # the robot's lines are wide and translucent under the dashed path, so that the path
    # stays visible where the robot follows it; the legend sits in the empty centre
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    for k, (law, res) in enumerate(runs.items()):
        ax.plot(res["x"], res["y"], f"C{k}", lw=4, alpha=0.45, label=f"robot P, {law}")
    if circle:
        psi = np.linspace(0, 2 * np.pi, 400)
        ax.plot(2 * np.cos(psi), 2 * np.sin(psi), "k--", lw=1.2, label="path (R = 2 m)",
                zorder=3)
    else:
        xr, yr = traced_path(next(iter(runs.values())))
        ax.plot(xr, yr, "k--", lw=1.2, label="path (as R traced it)", zorder=3)
    first = next(iter(runs.values()))
    ax.plot(first["x"][0], first["y"][0], "ko", ms=5, label="start", zorder=4)
    ax.set(xlabel="x [m]", ylabel="y [m]", title=f"Trajectory, c = {c:g} m", aspect="equal")
    ax.grid(True)
    ax.legend(loc="center" if circle else "best", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"trajectory{suffix}.png", dpi=120)

    fig, axes = plt.subplots(1, 2 if COUPLING in runs else 1, figsize=(12, 3.5), squeeze=False)
    ax = axes[0][0]
    for law, res in runs.items():
        ax.plot(res["time"], res["a_hat"], label=rf"$\hat a$, {law}")
    ax.axhline(5.0, color="k", ls="--", lw=1, label="true a = b/(2 r J) = 5")
    ax.set(xlabel="t [s]", ylabel=r"$\hat a$ [1/(kg m$^2$)]", title="Adaptive estimate")
    ax.grid(True)
    ax.legend(fontsize=8)
    if COUPLING in runs:
        ax = axes[0][1]
        res = runs[COUPLING]
        for name, true, label in (("beta_hat", 2 * R * M * c / B, "2 r m c / b"),
                                  ("mu_hat", M * c, "m c")):
            line, = ax.plot(res["time"], res[name], label=name)
            ax.axhline(true, color=line.get_color(), ls="--", lw=1, label=f"true {label}")
        ax.set(xlabel="t [s]", ylabel="[kg m]", title="Coupling estimates")
        ax.grid(True)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / f"a_hat{suffix}.png", dpi=120)
    plt.close("all")


def summary(law, res, circle=True):
    t = res["time"]
    above = np.nonzero(np.abs(res["e_y"]) >= 0.01)[0]
    settle = t[above[-1] + 1] if above.size and above[-1] + 1 < len(t) else None
    print(f"  {law}:")
    print(f"    final e_y     = {res['e_y'][-1]: .3e} m")
    print(f"    final e_theta = {res['e_theta'][-1]: .3e} rad")
    print(f"    final e_omega = {res['e_omega'][-1]: .3e} rad/s")
    print(f"    max |e_y| over [15, 20] s = {np.max(np.abs(res['e_y'][t >= 15.0])):.3e} m")
    print(f"    |e_y| < 1 cm from t = {settle:.2f} s on" if settle is not None
          else "    |e_y| >= 1 cm at the end")
    print(f"    max |u2|      = {np.max(np.abs(res['u2'])):.3f} N.m")
    print(f"    a_hat: {res['a_hat'][0]:.3f} -> {res['a_hat'][-1]:.3f} (true a = 5)")
    if circle:
        print(f"    distance from the circle at the end: "
              f"{abs(np.hypot(res['x'][-1], res['y'][-1]) - 2.0):.3e} m")
    else:
        print(f"    arc length travelled along the path: {res['s'][-1]:.3f} m")


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"),
                        help="the FMU (default target/fmu/DiffDriveRobot.fmu)")
    parser.add_argument("--out", default=str(ROOT / "out"), help="output folder (default out/)")
    parser.add_argument("--c", type=float, default=0.0,
                        help="centre-of-mass offset ahead of the axle [m] (0: the paper's)")
    parser.add_argument("--adapt-coupling", action="store_true",
                        help="also run the coupling-adaptive law, beside the paper's")
    parser.add_argument("--path", metavar="PATH",
                        help="lane-change, figure-eight, rectangle or a path FILE (.xodr, "
                             ".csv) instead of the circle")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    # the DefaultExperiment: 0..20 s, step 0.01 s
    start = {"c": args.c, **path_values(args.path)}
    runs = {PAPER: simulate_fmu(args.fmu, start_values=start)}
    if args.adapt_coupling:
        runs[COUPLING] = simulate_fmu(args.fmu, start_values={**start, "adapt_coupling": True})
    # every variant its own file names: the paper's run keeps the plain ones
    circle = args.path is None
    name = "" if circle else "_" + (args.path if args.path in BUILT_IN
                                    else pathlib.Path(args.path).stem)
    data = name + (f"_c{args.c:g}" if args.c else "")
    suffix = data + ("_coupling" if args.adapt_coupling else "")
    write_csv(str(out / f"paper_scenario{data}.csv"), runs[PAPER])
    if COUPLING in runs:
        write_csv(str(out / f"paper_scenario{data}_coupling.csv"), runs[COUPLING])
        est = runs[COUPLING]
    plot(runs, args.c, out, suffix, circle)

    where = "" if circle else f" on the path {args.path}"
    print(f"DiffDriveRobot, paper Section 5 scenario{where} (0..20 s, communication step "
          f"0.01 s), c = {args.c:g} m")
    for law, res in runs.items():
        summary(law, res, circle)
    if COUPLING in runs:
        print(f"    beta_hat -> {est['beta_hat'][-1]:.4f} (true 2 r m c / b = "
              f"{2 * R * M * args.c / B:.4f}), mu_hat -> {est['mu_hat'][-1]:.4f} "
              f"(true m c = {M * args.c:.4f})")
    print(f"wrote {out / f'paper_scenario{data}.csv'} and fig3_errors{suffix}.png, "
          f"fig4_u2{suffix}.png, trajectory{suffix}.png, a_hat{suffix}.png in {out}")


if __name__ == "__main__":
    main()
