"""Every test runs against its own temporary store (BREAKFAST_HOME)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from breakfast_cli.command_line.app import app


@pytest.fixture(autouse=True, scope="session")
def texture_cache(tmp_path_factory):
    """Label textures are painted into a cache of the test session's own, not the user's."""
    os.environ["BREAKFAST_CACHE"] = str(tmp_path_factory.mktemp("cache"))


@pytest.fixture(autouse=True)
def home(tmp_path, monkeypatch) -> Path:
    h = tmp_path / "home"
    monkeypatch.setenv("BREAKFAST_HOME", str(h))
    return h


@pytest.fixture
def no_home(tmp_path, monkeypatch) -> Path:
    """Neither --home nor $BREAKFAST_HOME: the platform's data dir, moved into tmp_path (XDG)."""
    monkeypatch.delenv("BREAKFAST_HOME", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg-data"))
    import platformdirs

    platform = Path(platformdirs.user_data_dir("breakfast-cli", appauthor=False))
    assert tmp_path in platform.parents
    return platform


class Run:
    """Invoke `breakfast ...` in-process; .json() parses stdout."""

    def __init__(self):
        self.runner = CliRunner()

    def __call__(self, *args, code: int = 0):
        result = self.runner.invoke(app, [str(a) for a in args])
        assert result.exit_code == code, (
            f"breakfast {' '.join(map(str, args))} exited {result.exit_code}, wanted {code}\n"
            f"stdout: {result.stdout}\nstderr: {result.stderr}\n{result.exception!r}"
        )
        if code == 2:
            assert result.exception is None or isinstance(result.exception, SystemExit)
            lines = [line for line in result.stderr.splitlines() if line.strip()]
            assert lines and "Traceback" not in result.stderr and "Traceback" not in result.stdout
            if lines[0].startswith("error:"):
                assert len(lines) == 1, result.stderr
        return result

    def json(self, *args):
        return json.loads(self(*args, "--json").stdout)


@pytest.fixture
def run() -> Run:
    return Run()


@pytest.fixture
def taught(run, home):
    run("teach", "--from-file", "paper-7")
    return home


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


# For a child a test sends Ctrl-C to: SIGINT back at its default in the child before it runs, so
# Python installs its KeyboardInterrupt handler there however this test process was started (a
# shell's background job, a pytest-xdist worker or a CI runner may hand SIGINT down ignored).
INTERRUPTIBLE = {"preexec_fn": _default_sigint}


def cli_subprocess(*args, env=None, check=True, **kw):
    """`python -m breakfast_cli ...` in a fresh process (for concurrency and import checks)."""
    full_env = dict(os.environ, **(env or {}))
    proc = subprocess.run(
        [sys.executable, "-m", "breakfast_cli", *map(str, args)], capture_output=True, text=True, env=full_env, **kw
    )
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def refused_before_any_run(run, home: Path, out: Path, monkeypatch, args, message) -> None:
    """``args`` (with {tmp} for ``out``, the cwd) fail with one line holding ``message``: no setup
    started, the store and ``out`` as they were."""
    import breakfast_cli.sessions.episode as episode

    monkeypatch.chdir(out)
    started = []
    monkeypatch.setattr(episode, "run_setup", lambda *a, **k: started.append(1))
    before, files = snapshot(home), sorted(out.rglob("*"))
    err = run(*[a.replace("{tmp}", str(out)) for a in args], code=2).stderr
    assert message in err and len(err.strip().splitlines()) == 1, err
    assert not started and snapshot(home) == before and sorted(out.rglob("*")) == files


def snapshot(home: Path) -> dict[str, bytes]:
    """Every file in a store (but the lock), to show a failed command changed nothing."""
    if not home.exists():
        return {}
    return {p.name: p.read_bytes() for p in home.iterdir() if p.is_file() and p.name != ".lock"}
