"""Benchmark of DiffDriveRobot.fmu: stepping cost through the C ABI against the model's own
step function, instruction counts, accuracy per communication step, the share of an fmpy
run spent inside the FMU, the right-hand side on each built-in path against the circle's,
and the work-precision table and plot: error against
time per 20 s run for the FMU's RK4 and adaptive solvers, the C limit
(examples/bench/c/limit.c, built by scripts/bench) and fmpy's CVode on the Model Exchange
interface. Run it with `scripts/bench` (which builds everything first).

Timings come from examples/bench/src/main.rs (native, dlopen, interleaved runs, medians);
instruction counts from valgrind's callgrind (repeatable on a noisy machine); accuracy from
the independent scipy solution of tests/support/reference.py.
"""
import argparse
import gzip
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile

import numpy as np
from fmpy import simulate_fmu

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "support"))
import reference  # noqa: E402

FMU = ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"
BENCH = ROOT / "target" / "release" / "bench"
LIMIT = ROOT / "target" / "limit" / "liblimit.so"
# the shared plain-C closed loop speed is judged against (built by scripts/bench from
# ../shared/bench/limit2.c, never copied here), and its long-double build for its reference
LIMIT2 = ROOT / "target" / "limit" / "limit2"
LIMIT2_LD = ROOT / "target" / "limit" / "limit2_ld"
# (the FMU's configuration, limit2's method and parameter): the same steps, errors compared
AGAINST_LIMIT2 = [(("fmu-rk4", h), ("rk4", h)) for h in (1e-3, 2e-3, 5e-3)] + [
    (("fmu-dp5", tol), ("dp5", tol)) for tol in (1e-6, 1e-8, 1e-10)]
ROUNDS, REPEAT = 11, 15
OUT = ROOT / "target" / "bench"
ERRORS = ("e_y", "e_theta", "e_omega", "rho_hat")


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def results(text):
    out = {}
    for line in text.splitlines():
        if line.startswith("result "):
            fields = dict(kv.split("=") for kv in line.split()[1:])
            key = fields.pop("step", None)
            out.setdefault(key, {}).update({k: float(v) for k, v in fields.items()})
    return out


def instructions(so, xml, mode, h):
    proc = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                           str(BENCH), so, xml, mode, str(h)],
                          capture_output=True, text=True, check=True)
    return int(re.search(r"Collected : (\d+)", proc.stderr).group(1))


def main():
    with tempfile.TemporaryDirectory() as folder:
        report(pathlib.Path(folder))


def report(tmp):
    """Every figure of the benchmark, with the FMU unpacked in `tmp`."""
    zipfile.ZipFile(FMU).extractall(tmp)
    so = str(tmp / "binaries" / "linux64" / "DiffDriveRobot.so")
    xml = str(tmp / "modelDescription.xml")

    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"FMU size: {FMU.stat().st_size} bytes "
          f"(DiffDriveRobot.so {pathlib.Path(so).stat().st_size} bytes, stripped)\n")

    native = subprocess.run([str(BENCH), so, xml], capture_output=True, text=True, check=True)
    print(native.stdout)
    timing = results(native.stdout)

    # the built-in paths' right-hand side against the circle's, interleaved in one run
    paths = subprocess.run([str(BENCH), so, xml, "paths"], capture_output=True, text=True,
                           check=True)
    print("\n".join(line for line in paths.stdout.splitlines()
                    if not line.startswith("paths ")) + "\n")

    # reading one road of the largest town of the corpus (tests/roads/), 2.9 MB
    town = tmp / "Town05.xodr"
    town.write_bytes(gzip.decompress((ROOT / "tests" / "roads" / "carla" /
                                      "Town05.xodr.gz").read_bytes()))
    roads = subprocess.run([str(BENCH), so, xml, "roads", str(town)], capture_output=True,
                           text=True, check=True)
    print("\n".join(line for line in roads.stdout.splitlines()
                    if not line.startswith("load ")) + "\n")

    if shutil.which("valgrind"):
        # per-step instructions: the difference of a 20000- and a 40000-step run
        per = {}
        for mode in ("fmu", "direct"):
            a = instructions(so, xml, mode, 1e-3)
            b = instructions(so, xml, mode, 5e-4)
            per[mode] = (b - a) / 20000
        print("instructions per 1 ms step (callgrind, DoStep + GetReal of every output): "
              f"FMU {per['fmu']:.0f}, direct {per['direct']:.0f}, "
              f"FMU/direct {per['fmu'] / per['direct']:.4f}\n")

    # exact derivatives: a directional derivative against an evaluation, and the Jacobian;
    # then the system's libm against the portable libm crate (issue 27)
    for mode in ("jacobian", "dual", "libm"):
        derivatives = subprocess.run([str(BENCH), so, xml, mode], capture_output=True,
                                     text=True, check=True)
        print("\n".join(line for line in derivatives.stdout.splitlines()
                        if not line.startswith("result ")))
    print()

    print("accuracy against the independent scipy solution (max |deviation| over 0..20 s):")
    print(f"{'step':>8} {'e_y':>10} {'e_theta':>10} {'e_omega':>10} {'rho_hat':>10}")
    for h in (1e-4, 1e-3, 1e-2):
        res = simulate_fmu(str(FMU), stop_time=20.0, step_size=h, output_interval=h)
        ref = reference.solve(res["time"])
        devs = [np.max(np.abs(res[n] - ref[n])) for n in ("e_y", "e_theta", "e_omega", "rho_hat")]
        print(f"{h:>8} " + " ".join(f"{d:>10.2e}" for d in devs))

    h = 1e-3
    runs = []
    for _ in range(3):
        start = time.perf_counter()
        simulate_fmu(str(FMU), stop_time=20.0, step_size=h, output_interval=h)
        runs.append(time.perf_counter() - start)
    fmpy_s = min(runs)
    fmu_s = timing[str(h)]["fmu_ns"] * 20000 * 1e-9
    print(f"\nfmpy.simulate_fmu at 1 ms (20000 steps): {fmpy_s:.3f} s, of which the FMU's own "
          f"stepping and output reads {fmu_s * 1e3:.1f} ms = {100 * fmu_s / fmpy_s:.1f} %\n")

    rows = work_precision(so, xml) if LIMIT.exists() else []
    if LIMIT2.exists() and LIMIT.exists():
        against_limit2(so, xml, rows)
    elif not LIMIT2.exists():
        print("\n(no ../shared/bench/limit2.c here: the comparison with limit2 is skipped)")


def fmu_run_us(so, xml, kind, setting):
    """The fastest of REPEAT 20 s runs of one configuration through the C ABI (every Real
    output read after each 10 ms step), in microseconds."""
    proc = subprocess.run([str(BENCH), so, xml, "precision", str(LIMIT),
                           str(OUT / "single-reference.csv"), kind, str(setting)],
                          capture_output=True, text=True, check=True,
                          env={**os.environ, "BENCH_REPEAT": str(REPEAT)})
    return float(re.search(r": ([0-9.]+) us, error", proc.stdout).group(1))


def limit2_run(method, setting, reference):
    proc = subprocess.run([str(LIMIT2), method, str(setting), str(REPEAT), str(reference), "hit"],
                          capture_output=True, text=True, check=True)
    fields = dict(kv.split("=") for kv in proc.stdout.split()[1:])
    return float(fields["ns_min"]) / 1e3, float(fields["err"])


def against_limit2(so, xml, rows):
    """The FMU against limit2 at the same steps, interleaved: ROUNDS rounds, each the fastest of
    REPEAT runs of every configuration of both, so that the machine's noise hits both alike;
    per-round ratios. The FMU's errors are those of the work-precision `rows` (against limit.c's
    long-double RK4 at 10 us), limit2's against its own long-double DOP853 at 0.25 ms."""
    reference = OUT / "limit2-reference.csv"
    subprocess.run([str(LIMIT2_LD), "ref", "40", str(reference)], capture_output=True, check=True)
    times = {pair: ([], []) for pair in AGAINST_LIMIT2}
    errors = {}
    for _ in range(ROUNDS):
        for pair in AGAINST_LIMIT2:
            (kind, setting), (method, param) = pair
            times[pair][0].append(fmu_run_us(so, xml, kind, setting))
            us, err = limit2_run(method, param, reference)
            times[pair][1].append(us)
            errors[pair] = err
    print(f"\nagainst limit2 (../shared/bench/limit2.c, cc -O3), {ROUNDS} interleaved rounds, "
          f"each the fastest of {REPEAT} 20 s runs (10 ms communication steps; the FMU reads "
          "every Real output after each step):\n")
    print("| FMU | limit2 | FMU us | limit2 us | FMU / limit2 (median, range over rounds) "
          "| FMU error | limit2 error |")
    print("|---|---|---|---|---|---|---|")
    for pair in AGAINST_LIMIT2:
        (kind, setting), (method, param) = pair
        fmu, c = np.array(times[pair][0]), np.array(times[pair][1])
        ratios = fmu / c
        err = next(e for k, st, _, e in rows if (k, st) == (kind, setting))
        print(f"| {kind} {setting:.0e} | {method} {param:.0e} hit | {np.median(fmu):.0f} | "
              f"{np.median(c):.0f} | {np.median(ratios):.2f} ({ratios.min():.2f}-{ratios.max():.2f}) "
              f"| {err:.1e} | {errors[pair]:.1e} |")


def work_precision(so, xml):
    """The FMU's solvers and the C limit timed interleaved by the native bench; CVode (Model
    Exchange through fmpy) timed here, best of three. Errors against the long-double
    reference the bench writes."""
    OUT.mkdir(parents=True, exist_ok=True)
    ref_csv = OUT / "reference.csv"
    proc = subprocess.run([str(BENCH), so, xml, "precision", str(LIMIT), str(ref_csv)],
                          capture_output=True, text=True, check=True)
    rows = []
    for line in proc.stdout.splitlines():
        if line.startswith("wp "):
            f = dict(kv.split("=") for kv in line.split()[1:])
            rows.append((f["kind"], float(f["setting"]), float(f["ns"]) / 1e3, float(f["error"])))
        elif line.startswith("reference:"):
            print(line)
    ref = np.genfromtxt(ref_csv, delimiter=",", names=True)
    for rtol in (1e-6, 1e-8, 1e-10, 1e-12):
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            res = simulate_fmu(str(FMU), fmi_type="ModelExchange", relative_tolerance=rtol,
                               output_interval=0.01, output=list(ERRORS))
            best = min(best, time.perf_counter() - start)
        err = max(np.max(np.abs(res[n] - ref[n])) for n in ERRORS)
        rows.append(("fmpy-cvode", rtol, best * 1e6, err))
    print("\nwork-precision, 0..20 s at 10 ms communication steps (max error of e_y, e_theta, "
          "e_omega, rho_hat over the 2001 points):\n")
    print("| integrator | h_max or tolerance | us per 20 s run | max error |")
    print("|---|---|---|---|")
    for kind, setting, us, err in rows:
        print(f"| {kind} | {setting:.0e} | {us:.0f} | {err:.1e} |")
    by = {(k, s): (us, e) for k, s, us, e in rows}
    if ("fmu-rk4", 1e-3) in by and ("c-rk4", 1e-3) in by:
        fmu, c, direct = by[("fmu-rk4", 1e-3)][0], by[("c-rk4", 1e-3)][0], by[("direct-rk4", 1e-3)][0]
        print(f"\nRK4 at 1 ms (80 000 evaluations): FMU / C limit {fmu / c:.3f}, "
              f"model's own step / C limit {direct / c:.3f}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    styles = {"fmu-rk4": "o-", "c-rk4": "o--", "fmu-dp5": "s-", "c-dp5": "s--",
              "fmpy-cvode": "^-", "direct-rk4": "x", "direct-dp5": "+"}
    for kind, style in styles.items():
        # joined in the order of the setting (h_max or tolerance)
        pts = [(us, e) for k, _, us, e in sorted(rows, key=lambda r: r[1]) if k == kind]
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, label=kind)
    ax.set_xlabel("microseconds per 20 s run (10 ms communication steps)")
    ax.set_ylabel("max error of e_y, e_theta, e_omega, rho_hat")
    ax.set_title(f"DiffDriveRobot work-precision ({cpu_name()})", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "work-precision.png", dpi=110)
    print(f"plot: {OUT / 'work-precision.png'}")
    return rows


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__,
                            formatter_class=argparse.RawDescriptionHelpFormatter).parse_args()
    main()
