"""The tree as the development pages describe it: every Rust file is one that `cargo fmt`
formats (no module hidden from rustfmt behind a macro), and every path the development pages
name exists."""
import pathlib
import re
import subprocess

import pytest

from paths import ROOT

PAGES = sorted((ROOT / "docs" / "src" / "development").glob("*.md"))
TRACKED = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout.split()
# what the build writes: named on the pages, never tracked
BUILT = {"calling-sequence.json", "calling-sequence.md", "variables.md", "fmus.txt"}


def formatted(folder):
    """The files `cargo fmt` formats in the workspace of `folder` (its verbose listing)."""
    proc = subprocess.run(["cargo", "fmt", "--all", "--", "--check", "-v"], cwd=folder,
                          capture_output=True, text=True, timeout=300)
    files = re.findall(r"^Formatting (\S+\.rs)$", proc.stdout, re.M)
    return {str((folder / f).resolve().relative_to(ROOT)) for f in files}


def test_cargo_fmt_formats_every_rust_file_of_the_tree():
    rust = {f for f in TRACKED if f.endswith(".rs")}
    # the fuzz crate is a workspace of its own (cargo-fuzz's)
    seen = formatted(ROOT) | formatted(ROOT / "fmu-src" / "fuzz")
    assert rust - seen == set(), "rustfmt never sees these"
    assert seen - rust == set(), "formatted but not tracked"


def named_paths(text):
    """The paths a page names in `code`: those with a slash from the repository's top
    (placeholders such as <crate> and globs aside), and bare file names."""
    for token in re.findall(r"`([^`\s]+)`", text):
        token = token.rstrip(",.:;")
        if "<" in token or token.startswith(("target/", "http", "-", "$", ".venv")):
            continue
        if re.fullmatch(r"\.?[\w\-]+(/[\w.\-*]+)*/?", token) and "/" in token:
            yield token
        elif re.fullmatch(r"[\w\-]+\.(rs|py|html|xodr)", token):
            yield token  # a file of the project's own kinds


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_path_a_development_page_names_exists(page):
    text = page.read_text()
    dirs = {str(p) for f in TRACKED for p in pathlib.PurePath(f).parents}
    top = {f.split("/")[0] for f in TRACKED}
    names = {f.rsplit("/", 1)[-1] for f in TRACKED}
    missing = []
    for token in named_paths(text):
        if "/" not in token:
            if token not in names and token not in BUILT:
                missing.append(token)
        elif token.split("/")[0] in top:
            path = token.rstrip("/")
            if "*" in path:
                if not list(ROOT.glob(path)):
                    missing.append(token)
            elif path not in TRACKED and path not in dirs:
                missing.append(token)
        # (a path that starts elsewhere is another tool's, or inside a folder just named)
    assert not missing, missing
