"""Nothing of a run is left in the temporary directory: what a killed process would leave there
(a texture written for one load) is kept in the cache instead, and the test session's own
temporary files stay under pytest's directory (conftest.py).  Dask: tests/test_cluster.py."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

pytest.importorskip("pybullet")


def test_the_calibration_card_is_loaded_from_the_cache_not_a_temporary_file(tmp_path, monkeypatch):
    import pybullet as p

    from breakfast_cli.robot.spec import BOARD_CARD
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


def test_the_session_keeps_temporary_files_under_pytests_directory(tmp_path_factory):
    base = tmp_path_factory.getbasetemp()
    assert Path(tempfile.gettempdir()).is_relative_to(base) and Path(os.environ["TMPDIR"]).is_relative_to(base)
