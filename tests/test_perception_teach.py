"""teach --sim-place and teach --image: what the robot saw is what is stored."""

from __future__ import annotations

import numpy as np
import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
import cv2  # noqa: E402,F401


def _memory(run):
    return run.json("memory", "list")


@pytest.mark.slow
def test_teach_sim_place_stores_what_was_seen(run, home):
    doc = run.json("teach", "cereal-morning", "--sim-place", "cereal,milk,bowl,spoon", "--seed", "1")
    assert set(doc) == {"name", "placed", "seen", "learning_error"}
    assert doc["name"] == "cereal-morning"
    assert sorted(doc["placed"]) == sorted(["cereal", "milk", "bowl", "spoon"])
    assert doc["learning_error"] == (sorted(doc["placed"]) != sorted(doc["seen"]))
    stored = {b["name"]: b["items"] for b in _memory(run)}
    assert sorted(stored["cereal-morning"]) == sorted(doc["seen"])
    # seeded: the same placement and seed sees the same
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.teaching import see_sim_placement

    cat = load_catalog()
    again = see_sim_placement(load_scene(catalog=cat), cat, ["cereal", "milk", "bowl", "spoon"], seed=1)
    assert again.seen == doc["seen"]


@pytest.mark.parametrize("args, message", [
    (["--sim-place", "milk,toast"], "unknown object 'toast'"),
    (["--sim-place", "milk,cup,cereal,bowl,spoon,apple,orange,honey,banana,bread"], "do not fit"),
    (["--sim-place", "milk,milk"], "twice"),
    (["--sim-place", "milk", "--items", "milk"], "not both"),
    (["--image", "nope.png"], "no such file"),
    (["--depth", "d.npy", "--items", "milk"], "go with --image"),
])
def test_teach_bad_input_leaves_the_store_unchanged(run, home, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run("teach", "keep", "--items", "milk,cup")
    before = _memory(run)
    result = run("teach", "x", *args, code=2)
    assert message in result.stderr
    assert _memory(run) == before


def test_teach_from_image_files(run, home, tmp_path):
    out = tmp_path / "cap"
    cap = run.json("capture", "--look", "kitchen-2", "--views", "1", "--seed", "2", "--out", out)
    view = cap["views"][0]
    expected = sorted({d["label"] for d in view["detections"]})
    doc = run.json("teach", "from-photo", "--image", out / view["rgb"], "--depth", out / view["depth_npy_m"],
                   "--camera", out / "detections.json")
    assert doc["seen"] and sorted(doc["seen"]) == expected
    stored = {b["name"]: b for b in _memory(run)}
    assert sorted(stored["from-photo"]["items"]) == expected
    # the 16-bit millimetre PNG works the same
    doc2 = run.json("teach", "from-photo", "--replace", "--image", out / view["rgb"], "--depth", out / view["depth_png_mm"],
                    "--camera", out / "detections.json")
    assert sorted(doc2["seen"]) == expected


def test_teach_image_bad_files(run, home, tmp_path):
    run("teach", "keep", "--items", "milk,cup")
    before = _memory(run)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"this is not a PNG")
    assert "not an image" in run("teach", "x", "--image", junk, "--depth", junk, code=2).stderr
    import cv2

    rgb = tmp_path / "rgb.png"
    cv2.imwrite(str(rgb), np.zeros((480, 640, 3), np.uint8))
    small = tmp_path / "small.npy"
    np.save(small, np.ones((10, 10), np.float32))
    assert "same size" in run("teach", "x", "--image", rgb, "--depth", small, code=2).stderr
    assert "needs --depth" in run("teach", "x", "--image", rgb, code=2).stderr
    assert "saw no catalog object" in run("teach", "x", "--image", rgb, "--depth",
                                          _flat_depth(tmp_path), code=2).stderr
    bad_model = tmp_path / "nomodel"
    assert _memory(run) == before
    del bad_model


def _flat_depth(tmp_path):
    p = tmp_path / "flat.npy"
    np.save(p, np.full((480, 640), 1.2, np.float32))
    return p
