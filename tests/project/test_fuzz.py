"""The fuzz target (fmu-src/fuzz, libFuzzer with AddressSanitizer) on each FMU of the
registry (FUZZ_FMU names it) for a bounded time from the FMU's checked-in seed corpus
(fmu-src/fmus/<crate>/fuzz/<FMU>.tar.gz), through the FMI 2.0 and the FMI 3.0 functions: no crash,
no fmi2Fatal or fmi3Fatal, no non-finite value after an OK status, no leak, no call over
10 s; and the SSP checker's target (`build-fmu --check-ssp`) from its seeds
(fmu-src/fuzz/seeds/ssp.tar.gz): every archive answered, no crash or panic; and the
path-file parsers' target from theirs (fmu-src/fuzz/seeds/path_file.tar.gz: the shipped
files and broken ones): every text answered with a chain or a refusal naming the file. Prints libFuzzer's
executions and coverage, which the book's Tests and fuzzing reports. FUZZ_SECONDS sets the time per target."""
import os
import re
import subprocess
import tarfile

import pytest

from fmus import NAMES
from paths import ROOT

SRC = ROOT / "fmu-src"
SEEDS = SRC / "fuzz" / "seeds"


def fmu_seeds(name):
    """An FMU's seed corpus, in its folder: fmu-src/fmus/<crate>/fuzz/<FMU>.tar.gz."""
    found = list(SRC.glob(f"fmus/*/fuzz/{name}.tar.gz"))
    assert len(found) == 1, (name, found)
    return found[0]
SECONDS = int(os.environ.get("FUZZ_SECONDS", "60"))
ENV = dict(os.environ, RUSTC_BOOTSTRAP="1")  # cargo-fuzz needs nightly flags

pytestmark = pytest.mark.full


def fuzz(command, *args):
    """`cargo fuzz <command>` on the fuzz crate, named by --fuzz-dir: cargo-fuzz 0.13 looks
    for `fuzz/` beside the workspace's top Cargo.toml, not in the folder it runs in."""
    return ["cargo", "fuzz", command, "--fuzz-dir", str(SRC / "fuzz"), *args]


@pytest.fixture(scope="module")
def fuzz_build():
    proc = subprocess.run(fuzz("build"), cwd=SRC, env=ENV, capture_output=True,
                          text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_every_fmu_has_a_fuzz_target_and_a_seed_corpus(fuzz_build, tmp_path):
    targets = subprocess.run(fuzz("list"), cwd=SRC, env=ENV, capture_output=True,
                             text=True, check=True).stdout.split()
    assert targets == ["fmus", "path_file", "ssp"]
    # the target names the FMUs it fuzzes when FUZZ_FMU names none of them
    (tmp_path / "corpus").mkdir()
    proc = subprocess.run(fuzz("run", "fmus", str(tmp_path / "corpus"), "--",
                           "-runs=1", f"-artifact_prefix={tmp_path}/"), cwd=SRC,
                          env=dict(ENV, FUZZ_FMU="NoSuchFMU"), capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode != 0
    listed = re.search(r"names no FMU; these are: ([\w, ]+)", proc.stderr).group(1).split(", ")
    assert sorted(listed) == sorted(NAMES)
    for name in NAMES:
        with tarfile.open(fmu_seeds(name)) as seeds:
            assert len(seeds.getnames()) > 100, name


@pytest.mark.parametrize("name", NAMES)
def test_fuzzing_finds_no_crash_fatal_or_non_finite_value_in(name, fuzz_build, tmp_path):
    runs, seeded, cov = run_target("fmus", fmu_seeds(name), tmp_path,
                                   dict(ENV, FUZZ_FMU=name))
    print(f"{name}: {runs} executions in {SECONDS} s from {seeded} seeds, "
          f"{cov[0]} coverage edges, {cov[1]} features")
    assert runs > 50 * SECONDS, f"only {runs} executions"

def run_target(target, seeds, tmp_path, env):
    """libFuzzer's (executions, seeds, edges, features) of `target` run from `seeds`."""
    corpus = tmp_path / "corpus"
    with tarfile.open(seeds) as archive:
        archive.extractall(corpus, filter="data")
    seeded = len(list(corpus.iterdir()))
    proc = subprocess.run(
        fuzz("run", target, str(corpus), "--", f"-max_total_time={SECONDS}", "-timeout=10",
             "-rss_limit_mb=4096", "-print_final_stats=1", f"-artifact_prefix={tmp_path}/"),
        cwd=SRC, env=env, capture_output=True, text=True, timeout=SECONDS + 600)
    log = proc.stderr
    assert proc.returncode == 0, log[-4000:]
    runs = int(re.search(r"stat::number_of_executed_units: (\d+)", log).group(1))
    cov = re.findall(r"cov: (\d+) ft: (\d+)", log)[-1]
    return runs, seeded, cov


def test_fuzzing_the_path_file_parsers_finds_no_crash_or_panic(fuzz_build, tmp_path):
    runs, seeded, cov = run_target("path_file", SEEDS / "path_file.tar.gz", tmp_path, ENV)
    print(f"path_file: {runs} executions in {SECONDS} s from {seeded} seeds, {cov[0]} "
          f"coverage edges, {cov[1]} features")
    assert runs > 5 * SECONDS, f"only {runs} executions"


def test_fuzzing_the_ssp_checker_finds_no_crash_or_panic(fuzz_build, tmp_path):
    runs, seeded, cov = run_target("ssp", SEEDS / "ssp.tar.gz", tmp_path, ENV)
    print(f"ssp: {runs} executions in {SECONDS} s from {seeded} seeds, {cov[0]} coverage "
          f"edges, {cov[1]} features")
    assert runs > 5 * SECONDS, f"only {runs} executions"
