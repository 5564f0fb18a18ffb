"""Nothing of a run is left in the temporary directory: what a killed process would leave there
(a texture written for one load) is kept in the cache instead; a passing test session leaves
nothing in pytest's directory (pyproject.toml).  Dask: tests/test_cluster.py."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped


def test_the_calibration_card_is_loaded_from_the_cache_not_a_temporary_file(tmp_path, monkeypatch):
    import pybullet as p

    from breakfast_cli.body.spec import BOARD_CARD
    from breakfast_cli.world.calibration_target import print_card
    from breakfast_cli.world.textures import cache_dir

    tmp = tmp_path / "tmp"
    tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.setenv("BREAKFAST_CACHE", str(tmp_path / "cache"))
    loaded = []
    load = p.loadTexture
    monkeypatch.setattr(p, "loadTexture", lambda path, **kw: loaded.append(Path(path)) or load(path, **kw))
    client = p.connect(p.DIRECT)
    try:
        shape = p.createVisualShape(p.GEOM_BOX, halfExtents=[BOARD_CARD[0] / 2, BOARD_CARD[1] / 2, 0.001],
                                    physicsClientId=client)
        body = p.createMultiBody(0, baseVisualShapeIndex=shape, physicsClientId=client)
        print_card(client, body, -1)
        print_card(client, body, -1)  # a second robot: the same file
    finally:
        p.disconnect(client)
    assert len(loaded) == 2 and loaded[0] == loaded[1] and loaded[0].parent == cache_dir()
    assert loaded[0].is_file() and list(tmp.iterdir()) == []


def test_a_passing_session_leaves_nothing_in_pytests_directory(tmp_path):
    """pytest under this project's settings, on a test that writes into its tmp_path: nothing of it
    is left in pytest-of-USER once the session passes; a failing test's directory is kept."""
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    (tmp_path / "test_one.py").write_text(
        "def test_writes(tmp_path):\n    (tmp_path / 'out.txt').write_text('x')\n\n"
        "def test_fails_when_asked(tmp_path):\n    import os\n    (tmp_path / 'kept.txt').write_text('x')\n"
        "    assert not os.environ.get('FAIL_ONE')\n")
    temp = tmp_path / "temp"
    temp.mkdir()

    def session(fail: bool) -> list[Path]:
        env = {**{k: v for k, v in os.environ.items() if k != "FAIL_ONE"}, "TMPDIR": str(temp)}
        if fail:
            env["FAIL_ONE"] = "1"
        subprocess.run([sys.executable, "-m", "pytest", "-c", str(root / "pyproject.toml"), "--rootdir", str(tmp_path),
                        "-p", "no:cacheprovider", "-q", str(tmp_path / "test_one.py")], env=env, cwd=tmp_path,
                       capture_output=True, timeout=120)
        return [p for p in temp.rglob("*") if p.is_file()]

    assert session(fail=False) == []
    assert [p.name for p in session(fail=True)] == ["kept.txt"]
