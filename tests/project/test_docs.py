"""The README and the book (docs/) hold together: every relative link and image resolves (and
its #anchor names a heading there), every {{#include}} names a file, every page is in the
book's SUMMARY.md, and the README stays short. The book's build itself is `scripts/docs`
(mdBook), which the full tier runs."""
import re

import pytest

from paths import ROOT

BOOK = ROOT / "docs" / "src"
PAGES = sorted(BOOK.rglob("*.md"))
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
INCLUDE = re.compile(r"\{\{#include ([^}:]+)(?::[^}]*)?\}\}")


def slug(heading):
    """mdBook's (and GitHub's) anchor of a heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower())
    return text.replace(" ", "-")


def anchors(path):
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {slug(m) for m in re.findall(r"^#+ (.+)$", text, flags=re.M)}


def outside_code(text):
    return re.sub(r"```.*?```|`[^`\n]*`", "", text, flags=re.S)


@pytest.mark.parametrize("page", [ROOT / "README.md", *PAGES], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    broken = []
    for target in LINK.findall(outside_code(page.read_text())):
        if re.match(r"[a-z]+:", target):
            continue  # a web address
        file, _, anchor = target.partition("#")
        path = (page.parent / file).resolve() if file else page
        if not path.exists():
            broken.append(target)
        elif anchor and path.suffix == ".md" and anchor not in anchors(path):
            broken.append(f"{target} (no heading {anchor!r})")
    assert not broken, broken


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_include_names_a_file(page):
    missing = [f for f in INCLUDE.findall(page.read_text()) if not (page.parent / f).exists()]
    assert not missing, f"{missing} (target/fmu/calling-sequence.md is written by build-fmu)"


def test_every_page_of_the_book_is_in_its_summary():
    summary = (BOOK / "SUMMARY.md").read_text()
    listed = {(BOOK / t).resolve() for t in LINK.findall(summary)}
    assert {p.resolve() for p in PAGES} - {(BOOK / "SUMMARY.md").resolve()} == listed


def test_the_readme_is_at_most_200_lines():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 200
