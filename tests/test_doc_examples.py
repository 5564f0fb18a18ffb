"""The outputs shown in README.md and docs/ are what the commands print today (cogapp's --check)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytest.importorskip("cogapp", reason="cogapp is in the test extra: pip install -e '.[test]'")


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


@pytest.mark.slow  # it runs two simulated setups and the Gymnasium example among the rest
def test_every_shown_output_is_regenerated_unchanged_and_nothing_lands_in_the_repository():
    before = repository_changes()
    done = cog("--check", "--diff", *pages(), cwd=ROOT)
    assert done.returncode == 0, (
        "an example's output is stale: run `make docs-examples` and commit the result\n" + done.stdout + done.stderr)
    assert repository_changes() == before, "an example wrote into the repository"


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
