"""A user-defined speed profile through the v_ref input of DiffDriveRobot: the robot speeds
up from 1 to 1.5 m/s, slows to 0.5 m/s and returns to 1 m/s while following the circle.
Writes out/speed_profile.csv and out/speed_profile.png.

    python examples/speed_profile.py
"""
import argparse
import pathlib

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import write_csv

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu")

# piecewise linear v_ref(t): fmpy interpolates continuous inputs linearly between rows
PROFILE = np.array([(0.0, 1.0), (4.0, 1.0), (6.0, 1.5), (10.0, 1.5), (12.0, 0.5),
                    (16.0, 0.5), (17.0, 1.0), (20.0, 1.0)],
                   dtype=[("time", np.float64), ("v_ref", np.float64)])


def simulate():
    return simulate_fmu(FMU, stop_time=20.0, output_interval=0.01, input=PROFILE)


def main():
    out = ROOT / "out"
    out.mkdir(parents=True, exist_ok=True)
    res = simulate()
    write_csv(str(out / "speed_profile.csv"), res)
    v_ref = np.interp(res["time"], PROFILE["time"], PROFILE["v_ref"])
    lag = np.max(np.abs(res["v"] - v_ref))
    print(f"max |v - v_ref| {lag:.3f} m/s (first-order speed loop, k_v = 5 1/s); "
          f"final e_y {res['e_y'][-1]:.2e} m, max |e_y| after 8 s "
          f"{np.max(np.abs(res['e_y'][res['time'] > 8])):.2e} m")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(res["time"], v_ref, "k--", label="v_ref (input)")
    axes[0].plot(res["time"], res["v"], label="v")
    axes[0].set(ylabel="[m/s]", title="Speed profile")
    axes[1].plot(res["time"], res["e_y"], label="e_y [m]")
    axes[1].plot(res["time"], res["e_theta"], label="e_theta [rad]")
    axes[1].set(xlabel="t [s]", title="Path errors")
    for ax in axes:
        ax.grid(True)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "speed_profile.png", dpi=110)
    print(f"wrote {out / 'speed_profile.csv'} and {out / 'speed_profile.png'}")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
