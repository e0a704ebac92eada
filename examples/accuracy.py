"""The accuracy table of the book's "Measured figures": DiffDriveRobot's paper scenario at
communication steps of 1 ms, 10 ms and 0.1 s, with the default adaptive solver (tolerance
1e-10) and with RK4 at h_max = 1 ms (solver = 0), against the independent scipy solution
restarted at every output point (tests/support/reference.py, solve_tight); prints the largest
deviation of e_y, e_theta, e_omega and rho_hat over 0 to 20 s."""
import argparse
import pathlib
import sys

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))
import reference  # noqa: E402

ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")


def main():
    fmu = str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu")
    print("| communication step | adaptive, tolerance 1e-10 (default) | RK4, h_max = 1 ms |")
    print("|---|---|---|")
    for step in (1e-3, 1e-2, 1e-1):
        cells = []
        for start in ({}, {"solver": 0, "h_max": 1e-3}):
            res = simulate_fmu(fmu, stop_time=20.0, step_size=step, output_interval=step,
                               output=list(ERRORS), start_values=start)
            ref = reference.solve_tight(res["time"])
            cells.append(max(np.max(np.abs(res[n] - ref[n])) for n in ERRORS))
        print(f"| {step:g} s | {cells[0]:.1e} | {cells[1]:.1e} |")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
