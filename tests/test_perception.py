"""Perception from RGB-D: the shipped model, train/eval contracts, capture, YOLO via cv2.dnn,
and bad input."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import numpy as np
import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
import cv2  # noqa: E402

from breakfast_cli.base.errors import BreakfastError  # noqa: E402
from breakfast_cli.body.camera import head_camera_pose, look_at
from breakfast_cli.house.catalog import load_catalog  # noqa: E402
from breakfast_cli.perception.detector import load_detector  # noqa: E402
from breakfast_cli.synthetic.capture import observe_table  # noqa: E402
from breakfast_cli.world.camera import render_rgbd  # noqa: E402
from breakfast_cli.world.world import open_world  # noqa: E402

CATALOG = load_catalog()


def test_shipped_model_finds_what_is_on_the_dining_table():
    det = load_detector(None, CATALOG)
    items = ["milk", "cup", "cereal", "apple", "spoon"]
    with open_world(seed=4) as world:
        world.place_on_dining(items, np.random.default_rng(4))
        obs = observe_table(world, "dining", det, seed=4)
        found = {d.label: d for d in obs.objects}
        assert set(items) <= set(found), sorted(found)
        for name in items:
            true = world.object_pose(name)[0]
            assert math.dist(found[name].position, true) < 0.025, (name, found[name].position, true)


def test_shipped_model_tells_the_look_alikes_apart():
    """Milk and juice are one white carton, honey and jam one jar: only their print differs."""
    det = load_detector(None, CATALOG)
    items = ["milk", "juice", "honey", "jam"]
    with open_world(seed=6) as world:
        world.place_on_dining(items, np.random.default_rng(6))
        obs = observe_table(world, "dining", det, seed=6)
        found = {d.label: d for d in obs.objects}
        assert set(items) <= set(found), sorted(found)
        for name in items:
            assert math.dist(found[name].position, world.object_pose(name)[0]) < 0.025, name


def test_detector_sees_only_pixels(monkeypatch):
    """The inference path never asks the simulator: it runs with pybullet calls forbidden."""
    import pybullet

    det = load_detector(None, CATALOG)
    with open_world(seed=2) as world:
        for name, at in (("orange", (0.1, -0.12)), ("bowl", (0.05, 0.12))):
            world.set_object_pose(name, *world.rest_pose(name, "dining", at))
        t = world.table("dining")
        pose = head_camera_pose(t.approach, *look_at(t.approach, (*t.center, t.size[2]), 0.35), 0.35)
        frame = render_rgbd(world.client, pose, seed=5)
        for name in dir(pybullet):
            if callable(getattr(pybullet, name)) and not name.startswith("_"):
                monkeypatch.setattr(pybullet, name, _forbidden)
        dets = det.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
        monkeypatch.undo()
    assert {"orange", "bowl"} <= {d.label for d in dets}


def _forbidden(*args, **kwargs):
    raise AssertionError("perception called into the simulator")


@pytest.mark.slow
def test_train_and_eval_json_contract(run, tmp_path):
    model = tmp_path / "model"
    summary = run.json("perception", "train", "--images", "6", "--seed", "3", "--model-dir", model)
    assert summary["images"] == 6 and summary["segments"] > 0
    assert (model / "model.json").is_file() and (model / "rtrees.yml.gz").is_file()
    report = run.json("perception", "eval", "--images", "3", "--seed", "3", "--model-dir", model)
    assert report["images"] == 3
    assert set(report) >= {"images", "classes", "position_error_m", "ms_per_frame"}
    for name, row in report["classes"].items():
        assert name in CATALOG
        assert set(row) == {"precision", "recall", "support"}
        assert 0.0 <= row["precision"] <= 1.0 and 0.0 <= row["recall"] <= 1.0
        assert isinstance(row["support"], int)
    assert set(report["position_error_m"]) == {"median", "p95"}
    assert report["ms_per_frame"] > 0
    assert report["household"] == "tidy" and report["protocol"] == "arrangements"
    assert report["distractors"] == {"seen": 0, "taken_for_objects": 0, "as": {}}  # none in the tidy house
    # same seed, same figures (timings aside)
    again = run.json("perception", "eval", "--images", "3", "--seed", "3", "--model-dir", model)
    assert again["classes"] == report["classes"]
    cluttered = run.json("perception", "eval", "--images", "2", "--seed", "3", "--model-dir", model,
                         "--household", "cluttered")
    assert cluttered["household"] == "cluttered" and cluttered["protocol"] == "household"
    dis = cluttered["distractors"]
    assert dis["seen"] > 0 and dis["taken_for_objects"] == sum(dis["as"].values())
    assert set(dis["as"]) <= set(CATALOG.names)
    # the look-alikes (same shape and size in the catalog) and how often one was taken for the other
    assert {"milk->juice", "juice->milk", "honey->jam", "jam->honey"} <= set(cluttered["lookalike_confusion"])
    assert all(isinstance(v, int) and v >= 0 for v in cluttered["lookalike_confusion"].values())


def test_capture_writes_annotated_rgb_depth_and_json(run, tmp_path):
    out = tmp_path / "cap"
    doc = run.json("capture", "--look", "kitchen-2", "--views", "1", "--seed", "1", "--out", out)
    view = doc["views"][0]
    rgb = cv2.imread(str(out / view["annotated"]))
    raw = cv2.imread(str(out / view["rgb"]))
    depth = cv2.imread(str(out / view["depth_png_mm"]), cv2.IMREAD_UNCHANGED)
    assert rgb.shape == (480, 640, 3) and depth.shape == (480, 640) and depth.dtype == np.uint16
    assert np.load(out / view["depth_npy_m"]).shape == (480, 640)
    assert (rgb != raw).any()  # boxes drawn
    on_disk = json.loads((out / "detections.json").read_text())
    assert on_disk["table"] == "kitchen-2" and on_disk["views"][0]["detections"]
    labels = {d["label"] for d in on_disk["objects"]}
    assert labels and labels <= set(CATALOG.names)


@pytest.mark.parametrize("args, message", [
    (["capture", "--look", "kitchen-9", "--out", "x"], "unknown table"),
    (["capture", "--look", "dining", "--out", "x", "--detector", "tflite:x"], "unknown --detector"),
    (["capture", "--look", "dining", "--out", "x", "--detector", "darknet:a.cfg"], "CFG,WEIGHTS,NAMES"),
    (["capture", "--look", "dining", "--out", "x", "--detector", "darknet:a,b,c"], "no such file"),
    (["perception", "eval", "--images", "0"], "at least 1"),
    (["perception", "eval", "--household", "messy"], "unknown household 'messy' (choices: tidy, cluttered)"),
    (["--scene", Path(__file__).resolve().parent.parent / "sim_scenes" / "household.yaml", "perception", "eval",
      "--household", "cluttered"], "both name a household"),
])
def test_bad_input_is_one_line(run, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run(*args, code=2)
    assert message in result.stderr


def test_missing_or_corrupt_model_says_how_to_retrain(run, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    result = run("perception", "eval", "--images", "1", "--model-dir", empty, code=2)
    assert "missing" in result.stderr and "breakfast perception train" in result.stderr
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "model.json").write_text("{not json")
    (bad / "rtrees.yml.gz").write_bytes(b"\x1f\x8b garbage")
    result = run("perception", "eval", "--images", "1", "--model-dir", bad, code=2)
    assert "corrupt" in result.stderr and "breakfast perception train" in result.stderr
    src = Path(__file__).resolve().parent.parent / "data" / "perception" / "model.json"
    (bad / "model.json").write_text(src.read_text())
    result = run("perception", "eval", "--images", "1", "--model-dir", bad, code=2)
    assert "rtrees.yml.gz is corrupt" in result.stderr
    old = json.loads(src.read_text())
    old["format"] = 1  # a model from before the print features
    (bad / "model.json").write_text(json.dumps(old))
    result = run("perception", "eval", "--images", "1", "--model-dir", bad, code=2)
    assert "format 1" in result.stderr and "breakfast perception train" in result.stderr


# -- YOLO through cv2.dnn: a tiny Darknet model built here, loaded, run and decoded for real --

def build_tiny_darknet(d: Path, classes=("milk", "apple", "cup")) -> str:
    """A 1x1-conv YOLOv2 net on a 32x32 input: 'objectness' fires on red pixels, class 'apple'."""
    c = len(classes)
    filters = 5 + c
    cfg = ("[net]\nwidth=32\nheight=32\nchannels=3\n\n"
           f"[convolutional]\nfilters={filters}\nsize=1\nstride=1\npad=0\nactivation=linear\n\n"
           f"[region]\nanchors=2,2\nbias_match=1\nclasses={c}\ncoords=4\nnum=1\nsoftmax=1\nthresh=.4\n")
    (d / "tiny.cfg").write_text(cfg)
    bias = np.zeros(filters, np.float32)
    w = np.zeros((filters, 3, 1, 1), np.float32)
    w[4, :, 0, 0] = (20.0, -20.0, -20.0)  # objectness: red minus green and blue
    bias[4] = -7.0
    bias[5 + classes.index("apple")] = 6.0
    with open(d / "tiny.weights", "wb") as f:
        f.write(struct.pack("<iii", 0, 2, 0))  # darknet header: major, minor, revision
        f.write(struct.pack("<q", 0))  # images seen
        f.write(bias.tobytes())
        f.write(w.tobytes())
    (d / "tiny.names").write_text("\n".join(classes) + "\n")
    return f"darknet:{d / 'tiny.cfg'},{d / 'tiny.weights'},{d / 'tiny.names'}"


def test_darknet_yolo_load_forward_decode(tmp_path):
    spec = build_tiny_darknet(tmp_path)
    det = load_detector(spec, CATALOG)
    img = np.zeros((240, 320, 3), np.uint8)
    img[60:140, 200:280] = (230, 20, 20)  # RGB: a red square
    dets = det.detect(img)
    assert dets and all(d.label == "apple" for d in dets)
    for d in dets:
        x, y, w, h = d.box
        cx, cy = x + w / 2, y + h / 2
        assert 195 <= cx <= 285 and 55 <= cy <= 145, d.box
        assert d.position is None  # no depth given


def test_darknet_yolo_lifts_boxes_with_depth(tmp_path):
    det = load_detector(build_tiny_darknet(tmp_path), CATALOG)
    with open_world(seed=0) as world:
        world.place_on_dining(["apple"], np.random.default_rng(0))
        t = world.table("dining")
        (ax, ay, az), _ = world.object_pose("apple")
        pose = head_camera_pose(t.approach, *look_at(t.approach, (ax, ay, az), 0.3), 0.3)
        frame = render_rgbd(world.client, pose, seed=1)
        dets = det.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
        assert dets
        best = min(dets, key=lambda d: math.dist(d.position, (ax, ay, az)))
        assert math.dist(best.position, (ax, ay, az)) < 0.03


def test_yolo_names_must_match_the_catalog(tmp_path):
    spec = build_tiny_darknet(tmp_path, classes=("milk", "apple", "toaster"))
    with pytest.raises(BreakfastError, match="not in the catalog"):
        load_detector(spec, CATALOG)
