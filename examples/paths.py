"""The paths DiffDriveRobot follows, drawn by the FMU itself: each run starts on the path
(e_y(0) = e_theta(0) = e_omega(0) = 0) with the true estimate a_hat(0) = a = 5, so the
robot stays on it, and the projection R it traces is the path. The built-in paths
(path_type 2 lane change, 3 figure-eight, 4 rounded rectangle, at their default sizes) and
the files shipped in the FMU's resources/ (path_type 5), each with its joints marked and
the curvature c_r(s) the FMU reports (omega_r / s' = c_r).

Writes out/paths.png (all of them) and out/path_<name>.png (one each).

    python examples/paths.py [--fmu target/fmu/DiffDriveRobot.fmu] [--out out]
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
PATHS = [("lane change", {"path_type": 2}, 30.0),
         ("figure-eight", {"path_type": 3}, 28.0),
         ("rounded rectangle", {"path_type": 4}, 49.0),
         ("s-bend.xodr", {"path_type": 5, "path_file": "s-bend.xodr"}, 29.0),
         ("chicane.xodr", {"path_type": 5, "path_file": "chicane.xodr"}, 30.0),
         ("warehouse-loop.csv", {"path_type": 5, "path_file": "warehouse-loop.csv"}, 48.0)]
ON_THE_PATH = {"e_y_0": 0.0, "e_theta_0": 0.0, "e_omega_0": 0.0, "a_hat_0": 5.0}


def trace(fmu, start, stop):
    """x, y of the projection R, arc length s and curvature c_r = omega_r / s'."""
    res = simulate_fmu(fmu, stop_time=stop, output_interval=0.01,
                       start_values={**ON_THE_PATH, **start},
                       output=["x", "y", "theta", "e_y", "e_theta", "s", "omega_r", "v",
                               "joint_switch"])
    theta_r = res["theta"] - res["e_theta"]
    xr = res["x"] + res["e_y"] * np.sin(theta_r)
    yr = res["y"] - res["e_y"] * np.cos(theta_r)
    # on the path, s' = v cos e_theta / (1 - c_r e_y) = v: c_r = omega_r / v (eq. 20)
    return xr, yr, res["s"], res["omega_r"] / res["v"], res["joint_switch"]


def draw(ax_xy, ax_c, name, traced):
    xr, yr, s, c, switch = traced
    joint = np.nonzero(np.sign(switch[1:]) != np.sign(switch[:-1]))[0] + 1
    ax_xy.plot(xr, yr, "k", lw=1.5)
    ax_xy.plot(xr[joint], yr[joint], "o", color="C1", ms=4, label="joints")
    ax_xy.plot(xr[0], yr[0], "s", color="C2", ms=6, label="s = 0")
    ax_xy.set(title=name, xlabel="x [m]", ylabel="y [m]", aspect="equal")
    ax_xy.grid(True)
    ax_xy.legend(fontsize=7)
    ax_c.plot(s, c, "C0")
    ax_c.set(xlabel="s [m]", ylabel="$c_r$ [1/m]")
    ax_c.grid(True)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"),
                        help="the FMU (default target/fmu/DiffDriveRobot.fmu)")
    parser.add_argument("--out", default=str(ROOT / "out"), help="output folder (default out/)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    traced = {name: trace(args.fmu, start, stop) for name, start, stop in PATHS}
    fig, axes = plt.subplots(2, len(PATHS), figsize=(4 * len(PATHS), 6.5),
                             gridspec_kw={"height_ratios": [3, 1]})
    for k, (name, *_) in enumerate(PATHS):
        draw(axes[0][k], axes[1][k], name, traced[name])
    fig.tight_layout()
    fig.savefig(out / "paths.png", dpi=100)
    for name, *_ in PATHS:
        fig, (a, b) = plt.subplots(2, 1, figsize=(5, 6.5), gridspec_kw={"height_ratios": [3, 1]})
        draw(a, b, name, traced[name])
        fig.tight_layout()
        stem = name.split(".")[0].replace(" ", "-")
        fig.savefig(out / f"path_{stem}.png", dpi=100)
    plt.close("all")
    for name, (xr, yr, s, c, switch) in traced.items():
        joints = int(np.sum(np.sign(switch[1:]) != np.sign(switch[:-1])))
        print(f"{name:>20}: {s[-1]:7.2f} m, {joints} joints passed, "
              f"|c_r| <= {np.max(np.abs(c)):.3f} 1/m")
    print(f"wrote {out / 'paths.png'} and path_<name>.png in {out}")


if __name__ == "__main__":
    main()
