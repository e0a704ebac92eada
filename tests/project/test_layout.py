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


def body(text, name):
    """The body, braces included, of the one function `name` that `text` defines (`fn name`,
    or a row `name:` of an export table)."""
    found = [m.end() for m in re.finditer(rf"\bfn {name}\b|^\s*{name}:", text, re.M)]
    assert len(found) == 1, f"{name} is defined {len(found)} times"
    start = text.index("{", found[0])
    depth = 0
    for i in range(start, len(text)):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        if depth == 0:
            return text[start:i + 1]
    raise AssertionError(f"{name}'s body does not end")


def test_fmi2_do_step_reaches_the_integrator_through_the_six_files_the_layout_page_draws():
    page = (ROOT / "docs" / "src" / "development" / "layout.md").read_text()
    block = page.split("## One fmi2DoStep, end to end", 1)[1].split("```text\n", 1)[1]
    hops = [line.split(": ", 1) for line in block.split("```", 1)[0].strip().splitlines()]
    assert len(hops) <= 6, "fmi2DoStep passes through more than six files"
    assert hops[0][1] == "fmi2DoStep" and hops[-1][0].endswith("integrator/mod.rs")
    calls = []  # (file, function, its body), in the order of the call
    for file, names in hops:
        text = (ROOT / file).read_text()
        calls += [(file, n, body(text, n)) for n in names.split(", ")]
    for k in range(1, len(calls)):
        # the callee is called in its caller's body, or in the closure the caller's caller
        # hands it (fmi2DoStep gives `call` the step as a closure)
        callee = calls[k][1]
        bodies = [b for _, _, b in calls[max(0, k - 2):k]]
        assert any(re.search(rf"\b{callee}(::<[^>]*>)?\(", b) for b in bodies), \
            f"{calls[k - 1][0]}: {calls[k - 1][1]} does not call {callee}"
    integrator = calls[-1][2]
    assert re.search(r"\brk4::", integrator) and re.search(r"\bdp5::", integrator)


def test_no_fmu_links_the_build_side():
    """The description writing and the dependency derivation (`fmi-describe`) are not in the
    dependency graph of any FMU crate, so that no FMU's library carries them."""
    crates = sorted((ROOT / "fmu-src" / "fmus").glob("*/Cargo.toml"))
    assert len(crates) >= 4
    for manifest in crates:
        package = re.search(r'^name = "([^"]+)"', manifest.read_text(), re.M).group(1)
        tree = subprocess.run(["cargo", "tree", "-e", "normal", "-p", package, "--prefix", "none"],
                              cwd=ROOT, capture_output=True, text=True, check=True).stdout
        assert "fmi-glue " in tree, tree  # the runtime glue is there
        assert "fmi-describe " not in tree, f"{package} links the build side"
    assert not (ROOT / "fmu-src" / "fmi-glue" / "src" / "structure.rs").exists()
