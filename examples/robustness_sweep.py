"""Robustness sweep on Dask: the paper's 20 s scenario in DiffDriveRobot over the centre-of-mass
offset c, the true a = b/(2 r J), the initial errors and both laws (the paper's, and the
coupling-adaptive one of the book's "Beyond the paper"). Each run is summarized by its
steady lateral error max |e_y| over [15, 20] s; the table goes to out/robustness_sweep.csv,
the plots (steady |e_y| against c for both laws, the estimates over time) to
out/robustness_sweep.png.

By default the runs go to an in-process LocalCluster (nothing to set up); on an existing
cluster pass its scheduler, and the script ships the FMU to the workers itself:

    python examples/robustness_sweep.py [--quick] [--workers 2]
    python examples/robustness_sweep.py --scheduler tcp://HOST:8786
"""
import argparse
import contextlib
import csv
import itertools
import os
import pathlib
import shutil
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU = ROOT / "target" / "fmu" / "DiffDriveRobot.fmu"
B, R, M = 0.5, 0.1, 9.0
STEP, STOP, STEADY = 0.05, 20.0, 15.0
RECORDED = ["e_y", "beta_hat", "mu_hat", "a_hat", "tau1", "tau2"]
PLUGIN = "diffdrive-robot-fmu"
COLUMNS = ["law", "c", "a", "e_y_0", "e_theta_0", "status", "steady_e_y", "final_e_y",
           "max_e_y", "beta_hat", "mu_hat", "a_hat", "peak_torque"]


def grid(quick):
    """Cases as dicts: every combination of c, a, e_y(0), e_theta(0) and the two laws."""
    if quick:
        axes = ([0.0, 0.05, 0.1], [2.5, 10.0], [0.5], [0.2])
    else:
        axes = (list(np.round(np.linspace(0.0, 0.1, 11), 3)), [1.0, 2.5, 5.0, 10.0, 20.0],
                [-0.5, 0.0, 0.5, 1.0], [-0.5, -0.2, 0.0, 0.2, 0.5])
    return [dict(law=law, c=c, a=a, e_y_0=e_y, e_theta_0=e_theta)
            for law in ("paper", "coupling")
            for c, a, e_y, e_theta in itertools.product(*axes)]


def traced(case):
    """The runs whose estimates are kept over time: the paper's start and a, three c."""
    return (case["law"] == "coupling" and case["a"] == 2.5 and case["e_y_0"] == 0.5
            and case["e_theta_0"] == 0.2 and case["c"] in (0.02, 0.05, 0.1))


from distributed import WorkerPlugin


class RobotOnWorker(WorkerPlugin):
    """Carries the FMU's bytes to each worker, unpacks them there once and keeps one
    instance of DiffDriveRobot per worker, reset between runs (fmi2Reset)."""

    name = PLUGIN

    def __init__(self, fmu_bytes):
        self.fmu_bytes = fmu_bytes
        self.slave = None

    def setup(self, worker=None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        base = worker.local_directory if worker is not None else None
        self.dir = tempfile.mkdtemp(prefix="diffdrive-", dir=base)
        path = os.path.join(self.dir, "DiffDriveRobot.fmu")
        with open(path, "wb") as f:
            f.write(self.fmu_bytes)
        md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, self.dir + "/fmu"),
                               modelIdentifier=md.coSimulation.modelIdentifier,
                               instanceName="sweep")
        self.slave.instantiate()
        self.fresh = True
        # The stepping loop calls the library's functions directly, not through fmpy's
        # wrapper, untyped (a second handle of the same library: ctypes then converts
        # nothing), with every argument made once: the component, the communication points,
        # the step, the value references and the output buffer. That halves what Python
        # adds to the FMU's own time per run.
        import ctypes
        raw = ctypes.PyDLL(self.slave.dll._name)
        self.do_step, self.get_real = raw.fmi2DoStep, raw.fmi2GetReal
        self.component = ctypes.c_void_p(self.slave.component)
        n = int(round(STOP / STEP))
        self.times = [ctypes.c_double(k * STEP) for k in range(n)]
        self.step, self.no_set_prior = ctypes.c_double(STEP), ctypes.c_int(1)
        self.read = (ctypes.c_uint * len(RECORDED))(*[self.vr[n] for n in RECORDED])
        self.count = ctypes.c_size_t(len(RECORDED))
        # fmi2GetReal writes each step's outputs straight into their row of one table
        self.rows = np.empty((n + 1, len(RECORDED)))
        self.row = [ctypes.c_void_p(self.rows.ctypes.data + k * self.rows.strides[0])
                    for k in range(n + 1)]

    def teardown(self, worker=None):
        if self.slave is not None:
            self.slave.freeInstance()
            self.slave = None
        shutil.rmtree(self.dir, ignore_errors=True)

    def run(self, case):
        """One 20 s run: the summary row, and for traced cases the estimates over time."""
        from fmpy.fmi1 import FMICallException

        s, vr = self.slave, self.vr
        if not self.fresh:
            s.reset()
        self.fresh = False
        s.setupExperiment(startTime=0.0, stopTime=STOP)
        names = ["J", "c", "e_y_0", "e_theta_0"]
        s.setReal([vr[n] for n in names],
                  [B / (2 * R * case["a"]), case["c"], case["e_y_0"], case["e_theta_0"]])
        s.setBoolean([vr["adapt_coupling"]], [case["law"] == "coupling"])
        n = int(round(STOP / STEP))
        rows = self.rows
        rows.fill(np.nan)
        status = "ok"
        c, read, row = self.component, self.read, self.row
        do_step, get_real, m = self.do_step, self.get_real, self.count
        times, step, flag = self.times, self.step, self.no_set_prior
        try:
            s.enterInitializationMode()
            s.exitInitializationMode()
            for k in range(n + 1):
                if k > 0 and (code := do_step(c, times[k - 1], step, flag)) > 1:
                    raise FMICallException(function="fmi2DoStep", status=code)
                if (code := get_real(c, read, m, row[k])) > 1:
                    raise FMICallException(function="fmi2GetReal", status=code)
        except FMICallException as e:  # the robot reached the centre of curvature, say
            status = f"stopped: {e}"
        t = np.arange(n + 1) * STEP
        e_y = np.abs(rows[:, 0])
        last = rows[-1]
        summary = dict(case, status=status,
                       steady_e_y=np.max(e_y[t >= STEADY]), final_e_y=e_y[-1],
                       max_e_y=np.max(e_y), beta_hat=last[1], mu_hat=last[2], a_hat=last[3],
                       peak_torque=np.max(np.abs(rows[:, 4:6])))
        trace = rows[:, 1:4].copy() if traced(case) else None
        return summary, trace


def run_chunk(cases):
    """On a worker: the cases of one task through its plugin's FMU instance."""
    from distributed import get_worker

    robot = get_worker().plugins[PLUGIN]
    return [robot.run(case) for case in cases]


def sweep(cases, client, chunk=None, progress=True):
    """Summaries (in the order of `cases`) and traces, run on `client`'s workers."""
    from distributed import as_completed
    from tqdm import tqdm

    # four tasks per worker: few enough that the scheduler's round trips cost little, enough
    # to even out the load (the runs cost about the same)
    workers = max(1, len(client.scheduler_info()["workers"]))
    chunk = chunk or max(1, -(-len(cases) // (4 * workers)))
    chunks = [cases[i:i + chunk] for i in range(0, len(cases), chunk)]
    futures = client.map(run_chunk, chunks, pure=False)
    index = {f.key: i for i, f in enumerate(futures)}
    results = [None] * len(chunks)
    with tqdm(total=len(cases), unit="run", disable=not progress, desc="sweep") as bar:
        for future in as_completed(futures):
            results[index[future.key]] = future.result()
            bar.update(len(chunks[index[future.key]]))
    flat = [r for part in results for r in part]
    return [r[0] for r in flat], {i: r[1] for i, r in enumerate(flat) if r[1] is not None}


@contextlib.contextmanager
def connect(scheduler, workers, fmu):
    """A client on `scheduler` (or on a new LocalCluster of `workers` processes, its scratch
    space removed at the end) whose workers all carry the FMU."""
    import cloudpickle
    import dask
    from distributed import Client, LocalCluster

    # the plugin and the task function travel by value: workers need not see this file
    if __name__ != "__main__":
        cloudpickle.register_pickle_by_value(sys.modules[__name__])
    # the scheduler's and the workers' scratch space (dask leaves it behind otherwise)
    with tempfile.TemporaryDirectory(prefix="dask-") as scratch, \
            dask.config.set({"temporary-directory": scratch}):
        if scheduler:
            cluster, client = None, Client(scheduler)
            client.wait_for_workers(1, timeout=120)
        else:
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        try:
            client.register_plugin(RobotOnWorker(pathlib.Path(fmu).read_bytes()), name=PLUGIN)
            yield client
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def fmu_time_per_run(cases, fmu):
    """The FMU's own time per run of these cases, through its C ABI with the sweep's calls
    (the benchmark's `sweep` mode, examples/bench), in seconds; None if it is not built."""
    import subprocess
    import zipfile
    bench = ROOT / "target" / "release" / "bench"
    if not bench.exists():
        return None
    lines = [f"J={float(B / (2 * R * c['a']))!r} c={float(c['c'])!r} "
             f"e_y_0={float(c['e_y_0'])!r} e_theta_0={float(c['e_theta_0'])!r} "
             f"adapt_coupling={int(c['law'] == 'coupling')}" for c in cases]
    with tempfile.TemporaryDirectory() as folder:
        zipfile.ZipFile(fmu).extractall(folder)
        so = pathlib.Path(folder) / "binaries" / "linux64" / "DiffDriveRobot.so"
        proc = subprocess.run([str(bench), str(so), str(pathlib.Path(folder) / "modelDescription.xml"),
                               "sweep", repr(STEP), repr(STOP), ",".join(RECORDED)],
                              input="\n".join(lines), capture_output=True, text=True, check=True)
    fields = dict(kv.split("=") for kv in proc.stdout.split()[2:])
    return float(fields["fmu_us_per_run"]) * 1e-6


def write_table(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(float(r[k])) if isinstance(r[k], (float, np.floating))
                            else r[k]) for k in COLUMNS})


def by_c(rows):
    """Worst steady |e_y| over a and the initial errors, for each law and c."""
    table = {}
    for r in rows:
        key = (r["law"], r["c"])
        table[key] = max(table.get(key, 0.0), r["steady_e_y"])
    return table


def plot(rows, traces, cases, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = by_c(rows)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for law, label in (("paper", "paper's law (eq. 32-33)"), ("coupling", "coupling-adaptive")):
        cs = sorted(c for (lw, c) in table if lw == law)
        axes[0].semilogy(cs, [max(table[(law, c)], 1e-12) for c in cs], "o-", label=label)
    axes[0].set(xlabel="centre-of-mass offset c [m]",
                ylabel="worst max |e_y| over [15, 20] s [m]", title="Steady lateral error")
    t = np.arange(int(round(STOP / STEP)) + 1) * STEP
    for i, trace in sorted(traces.items(), key=lambda kv: cases[kv[0]]["c"]):
        c = cases[i]["c"]
        line, = axes[1].plot(t, trace[:, 0], label=f"beta_hat, c = {c:g} m")
        axes[1].axhline(2 * R * M * c / B, color=line.get_color(), ls=":", lw=1)
        line, = axes[1].plot(t, trace[:, 1], "--", label=f"mu_hat, c = {c:g} m")
        axes[1].axhline(M * c, color=line.get_color(), ls=":", lw=1)
    axes[1].set(xlabel="t [s]", ylabel="[kg m]",
                title="Estimates (dotted: true 2 r m c / b and m c)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.4)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scheduler", help="address of a running dask scheduler "
                        "(tcp://HOST:PORT); default: an in-process LocalCluster")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                        help="worker processes of the LocalCluster")
    parser.add_argument("--quick", action="store_true", help="a 12-run sweep (for the tests)")
    parser.add_argument("--fmu", default=str(FMU),
                        help="the FMU (default target/fmu/DiffDriveRobot.fmu)")
    parser.add_argument("--out", default=str(ROOT / "out"), help="output folder (default out/)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = grid(args.quick)
    with connect(args.scheduler, args.workers, args.fmu) as client:
        workers = len(client.scheduler_info()["workers"])
        start = time.perf_counter()
        rows, traces = sweep(cases, client)
        seconds = time.perf_counter() - start
    write_table(rows, out / "robustness_sweep.csv")
    plot(rows, traces, cases, out / "robustness_sweep.png")
    table = by_c(rows)
    print(f"\n{'c [m]':>6} {'paper: steady |e_y| [m]':>24} {'coupling: steady |e_y| [m]':>27}")
    for c in sorted({c for _, c in table}):
        print(f"{c:>6g} {table[('paper', c)]:>24.2e} {table[('coupling', c)]:>27.2e}")
    stopped = sum(r["status"] != "ok" for r in rows)
    rate = len(rows) / seconds
    print(f"{len(rows)} runs ({stopped} stopped early) on {workers} workers in {seconds:.1f} s: "
          f"{rate:.1f} runs/s")
    # every fourth run is enough for the FMU's own time per run
    per_run = fmu_time_per_run(cases[::4], args.fmu) if not args.scheduler else None
    if per_run:
        bound = workers / per_run
        print(f"the FMU alone: {per_run * 1e3:.3f} ms per run (the same runs through its C ABI, "
              f"target/release/bench sweep); {workers} workers could do {bound:.0f} runs/s, "
              f"the sweep is {bound / rate:.2f}x from that")
    print(f"wrote {out / 'robustness_sweep.csv'} and {out / 'robustness_sweep.png'}")


if __name__ == "__main__":
    main()
