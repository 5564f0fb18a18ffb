"""The outputs shown in README.md and docs/ are what the commands print today.

Every page is regenerated (cog -r) in a copy and compared with the page as committed.  Where the
program pins its numerics (x86-64 Linux, base/numerics.py) the two must be identical.  Elsewhere
(macOS, arm64, or BREAKFAST_NUMERICS=native) a figure measured from the simulation may
legitimately differ by its last digits, so those figures are masked before the comparison: every
decimal number, and a whole number given in mm, cm or simulated seconds.  The words around them
(correct, PE/ME/GE, which object, the day log) must still be the same.
"""

from __future__ import annotations

import difflib
import re
import shutil
import subprocess
import sys
from pathlib import Path

import cogapp  # noqa: F401 - the test extra, which make test installs
import pytest

from breakfast_cli.base import numerics

ROOT = Path(__file__).resolve().parent.parent

FIGURE = re.compile(r"(?<![\w.])\d+\.\d+(?![\d.])|(?<![\w.])\d+(?= ?(?:mm|cm|simulated s)\b)")
RULES = re.compile(r"[─━═┄┅┈┉]+")


def mask_figures(text: str) -> str:
    """The text with its measured figures as '#', and the layout they move (column widths, the
    rules of a table, where a line wraps) collapsed: what must agree on any platform."""
    text = FIGURE.sub("#", text)
    text = RULES.sub("─", text)
    return " ".join(text.split())


def figures_pinned() -> bool:
    """Whether the figures must be identical here: numerics pinned on x86-64 Linux."""
    return numerics.wanted() and numerics.is_x86_64_linux()


def cog(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cogapp", "-I", str(ROOT / "scripts"), *args],
                          cwd=cwd, capture_output=True, text=True, timeout=900)


def repository_changes() -> str | None:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        return None
    return subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT,
                          capture_output=True, text=True).stdout


def pages() -> list[str]:
    return ["README.md", *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md"))]


def stale(committed: str, regenerated: str, exact: bool) -> bool:
    return committed != regenerated if exact else mask_figures(committed) != mask_figures(regenerated)


@pytest.mark.slow  # it runs two simulated setups and the Gymnasium example among the rest
def test_every_shown_output_is_regenerated_unchanged_and_nothing_lands_in_the_repository(tmp_path):
    before = repository_changes()
    for rel in pages():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / rel, tmp_path / rel)
    done = cog("-r", *pages(), cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    exact = figures_pinned()
    for rel in pages():
        committed, regenerated = (ROOT / rel).read_text(), (tmp_path / rel).read_text()
        assert not stale(committed, regenerated, exact), (
            f"{rel}: an example's output is stale: run `make docs-examples` and commit the result\n"
            + "".join(difflib.unified_diff(committed.splitlines(True), regenerated.splitlines(True), rel, rel, n=1)))
    assert repository_changes() == before, "an example wrote into the repository"


def test_only_measured_figures_may_differ_where_numerics_are_not_pinned():
    shown = "│ milk   │ at its slot │ no │ 0.4 cm     │\nbelieved itself 0.9 cm off; camera 9 mm off\n80 simulated s"
    moved = "│ milk   │ at its slot │ no │ 10.6 cm    │\nbelieved itself 1.0 cm off; camera 11 mm off\n81 simulated s"
    assert stale(shown, moved, exact=True)
    assert not stale(shown, moved, exact=False)
    assert stale(shown, moved.replace("at its slot", "off its slot"), exact=False)  # an outcome is words
    assert stale("day 4: serving milk-in-a-cup", "day 5: serving milk-in-a-cup", exact=False)  # a count stays
    assert stale("breakfast correct", "breakfast wrong", exact=False)


def test_a_stale_output_fails_the_check(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("<!-- [[[cog\nfrom doc_examples import Shell\nShell().show('breakfast --version')\n]]] -->\n"
                    "```console\n$ breakfast --version\nbreakfast-cli 0.0.0-not-this-one\n```\n<!-- [[[end]]] -->\n")
    assert cog("--check", str(page), cwd=tmp_path).returncode != 0
    assert cog("-r", str(page), cwd=tmp_path).returncode == 0
    assert "0.0.0-not-this-one" not in page.read_text()
    assert cog("--check", str(page), cwd=tmp_path).returncode == 0


def test_every_page_with_output_generates_it():
    # A console block typed by hand would never be checked: every `$ breakfast` line is inside a cog block.
    for rel in pages():
        text = (ROOT / rel).read_text()
        inside = False
        for n, line in enumerate(text.splitlines(), 1):
            if "[[[cog" in line:
                inside = True
            elif "[[[end]]]" in line:
                inside = False
            elif line.startswith("$ breakfast") and not inside:
                pytest.fail(f"{rel}:{n}: a shown command output that cog does not generate: {line}")
