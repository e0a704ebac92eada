"""A copy of the repository's tracked files, to change as a page of the book says and build
there (the full tier's tests of "Adding an FMU" and "Adding a parameter")."""
import os
import shutil
import subprocess

from paths import ROOT

# one cargo target folder for every copy: the dependencies are built once
TARGET = ROOT / "target" / "copies"


def copy_repository(into):
    """The tracked files of the repository copied into `into`; returns their paths and
    contents, to tell afterwards what was edited."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    for f in files:
        (into / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / f, into / f)
    return {f: (into / f).read_bytes() for f in files}


def edited(into, before):
    """The tracked files whose contents differ from `before` (copy_repository's)."""
    return sorted(f for f, text in before.items() if (into / f).read_bytes() != text)


def build_fmus(repo):
    """build-fmu (linux64) in the copy `repo`; fails with its output unless it built."""
    build = subprocess.run(["cargo", "run", "--quiet", "--release", "-p", "build-fmu"],
                           cwd=repo, env=dict(os.environ, CARGO_TARGET_DIR=str(TARGET)),
                           capture_output=True, text=True, timeout=1800)
    assert build.returncode == 0, build.stderr[-3000:]
