"""Robustness of the adaptive path controller: a sweep over the true inertia parameter
a = b/(2 r J), the centre-of-mass offset c (where the paper's eq. 25 is no longer exact) and
the initial errors, each run the paper's 20 s scenario in DiffDriveRobot. Prints a table
of the worst final tracking error and the final estimate a_hat, writes out/sweep.csv and
out/sweep.png.

    python examples/robustness_sweep.py [--quick]
"""
import argparse
import itertools
import pathlib

import numpy as np
from fmpy import simulate_fmu
from tqdm import tqdm

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu")
B, R = 0.5, 0.1


def run(a, c, e_y_0, e_theta_0):
    start = {"J": B / (2 * R * a), "c": c, "e_y_0": e_y_0, "e_theta_0": e_theta_0}
    res = simulate_fmu(FMU, stop_time=20.0, output_interval=0.05, start_values=start)
    return {"a": a, "c": c, "e_y_0": e_y_0, "e_theta_0": e_theta_0,
            "final_e_y": abs(res["e_y"][-1]), "final_e_theta": abs(res["e_theta"][-1]),
            "max_e_y": np.max(np.abs(res["e_y"])), "final_a_hat": res["a_hat"][-1]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a small sweep (for the tests)")
    parser.add_argument("--out", default=str(ROOT / "out"))
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.quick:
        grid = list(itertools.product([2.5, 10.0], [0.0, 0.05], [0.5], [0.2]))
    else:
        grid = list(itertools.product([1.0, 2.5, 5.0, 10.0, 20.0], [0.0, 0.02, 0.05],
                                      [-0.5, 0.5, 1.0], [-0.5, 0.2]))
    rows = [run(*case) for case in tqdm(grid, desc="sweep", unit="run")]
    names = list(rows[0])
    np.savetxt(out / "sweep.csv", np.array([[r[n] for n in names] for r in rows]),
               delimiter=",", header=",".join(names), comments="")

    print(f"\n{'a':>6} {'c [m]':>6} {'worst |e_y(20)| [m]':>20} {'worst max|e_y| [m]':>19} "
          f"{'a_hat(20)':>10}")
    table = {}
    for (a, c), group in itertools.groupby(rows, key=lambda r: (r["a"], r["c"])):
        group = list(group)
        table[(a, c)] = group
        print(f"{a:>6g} {c:>6g} {max(r['final_e_y'] for r in group):>20.2e} "
              f"{max(r['max_e_y'] for r in group):>19.3f} "
              f"{np.mean([r['final_a_hat'] for r in group]):>10.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for c in sorted({k[1] for k in table}):
        a_values = sorted(k[0] for k in table if k[1] == c)
        axes[0].semilogy(a_values, [max(r["final_e_y"] for r in table[(a, c)]) for a in a_values],
                         "o-", label=f"c = {c:g} m")
        axes[1].plot(a_values, [np.mean([r["final_a_hat"] for r in table[(a, c)]])
                                for a in a_values], "o-", label=f"c = {c:g} m")
    axes[0].set(xlabel="true a = b/(2 r J)", ylabel="worst |e_y| at t = 20 s [m]",
                title="Final tracking error")
    axes[1].plot([min(k[0] for k in table), max(k[0] for k in table)],
                 [min(k[0] for k in table), max(k[0] for k in table)], "k--", lw=1,
                 label="a_hat = a")
    axes[1].set(xlabel="true a", ylabel="a_hat at t = 20 s", title="Estimate (mean)")
    for ax in axes:
        ax.grid(True)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "sweep.png", dpi=110)
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")


if __name__ == "__main__":
    main()
