"""The paper's Section 5 scenario through fmpy: DiffDriveRobot follows the circle of radius
2 m at 1 m/s from e_y(0) = 0.5 m, e_theta(0) = 0.2 rad, e_omega(0) = 0.1 rad/s with
a_hat(0) = 1 against the true a = 5.

Writes out/paper_scenario.csv and PNG plots like the paper's Fig. 3 (error coordinates) and
Fig. 4 (control u2), plus the x-y trajectory over the path and the estimate a_hat.

    python examples/paper_scenario.py [--fmu target/fmu/DiffDriveRobot.fmu] [--out out]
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


def plot(res, out):
    t = res["time"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, label in (("e_y", "$e_y$ [m]"), ("e_theta", r"$e_\theta$ [rad]"),
                        ("e_omega", r"$e_\omega$ [rad/s]")):
        ax.plot(t, res[name], label=label)
    ax.set(xlabel="t [s]", title="Fig. 3: state coordinates of the closed loop")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig3_errors.png", dpi=120)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, res["u2"], color="C3")
    ax.set(xlabel="t [s]", ylabel="$u_2$ [N.m]", title="Fig. 4: control input $u_2$")
    ax.grid(True)
    fig.tight_layout()
    fig.savefig(out / "fig4_u2.png", dpi=120)

    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    psi = np.linspace(0, 2 * np.pi, 400)
    ax.plot(2 * np.cos(psi), 2 * np.sin(psi), "k--", lw=1, label="path (R = 2 m)")
    ax.plot(res["x"], res["y"], "C0", label="robot P")
    ax.plot(res["x"][0], res["y"][0], "C0o", label="start")
    ax.set(xlabel="x [m]", ylabel="y [m]", title="Trajectory", aspect="equal")
    ax.grid(True)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "trajectory.png", dpi=120)

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t, res["a_hat"], label=r"$\hat a$")
    ax.axhline(5.0, color="k", ls="--", lw=1, label="true a = b/(2 r J) = 5")
    ax.set(xlabel="t [s]", ylabel=r"$\hat a$ [1/(kg m$^2$)]", title="Adaptive estimate")
    ax.grid(True)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "a_hat.png", dpi=120)
    plt.close("all")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"))
    parser.add_argument("--out", default=str(ROOT / "out"))
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    res = simulate_fmu(args.fmu)  # the DefaultExperiment: 0..20 s, step 0.01 s
    write_csv(str(out / "paper_scenario.csv"), res)
    plot(res, out)

    t = res["time"]
    settle = t[np.argmax(np.abs(res["e_y"]) < 0.01)] if np.any(np.abs(res["e_y"]) < 0.01) else None
    print("DiffDriveRobot, paper Section 5 scenario (0..20 s, communication step 0.01 s)")
    print(f"  final e_y     = {res['e_y'][-1]: .3e} m")
    print(f"  final e_theta = {res['e_theta'][-1]: .3e} rad")
    print(f"  final e_omega = {res['e_omega'][-1]: .3e} rad/s")
    print(f"  |e_y| < 1 cm from t = {settle:.2f} s" if settle is not None else "  |e_y| >= 1 cm")
    print(f"  max |u2|      = {np.max(np.abs(res['u2'])):.3f} N.m")
    print(f"  a_hat: {res['a_hat'][0]:.3f} -> {res['a_hat'][-1]:.3f} (true a = 5)")
    print(f"  distance from the circle at the end: "
          f"{abs(np.hypot(res['x'][-1], res['y'][-1]) - 2.0):.3e} m")
    print(f"wrote {out / 'paper_scenario.csv'} and fig3_errors.png, fig4_u2.png, "
          f"trajectory.png, a_hat.png in {out}")


if __name__ == "__main__":
    main()
