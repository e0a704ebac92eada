"""The paper's Section 5 scenario through DiffDriveRobot's Model Exchange interface, integrated
by fmpy's CVode at three tolerances and by its explicit Euler at three steps: the largest
deviation of e_y, e_theta, e_omega and rho_hat from the independent scipy solution
(tests/support/reference.py), and the best of three wall times. Run:
`.venv/bin/python examples/model_exchange.py` (after `cargo run --release -p build-fmu`)."""
import argparse
import pathlib
import sys
import time

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))
import reference  # noqa: E402

FMU = str(ROOT / "target" / "fmu" / "DiffDriveRobot.fmu")
ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")


def deviation(res):
    ref = reference.solve(res["time"])
    return max(np.max(np.abs(res[n] - ref[n])) for n in ERRORS)


def timed(**kwargs):
    best, res = float("inf"), None
    for _ in range(3):
        start = time.perf_counter()
        res = simulate_fmu(FMU, fmi_type="ModelExchange", **kwargs)
        best = min(best, time.perf_counter() - start)
    return res, best


def main():
    for rtol in (1e-6, 1e-8, 1e-10):
        res, secs = timed(relative_tolerance=rtol, output_interval=0.01)
        print(f"CVode rtol {rtol:g}: max deviation {deviation(res):.1e}, {secs * 1e3:.0f} ms")
    for step in (2e-3, 1e-3, 5e-4):
        res, secs = timed(solver="Euler", step_size=step, output_interval=step, stop_time=5.0)
        print(f"Euler step {step:g} s (0-5 s): max deviation {deviation(res):.1e}, "
              f"{secs * 1e3:.0f} ms")


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
