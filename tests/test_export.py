"""perception export: a YOLO / COCO dataset read back and checked against the renderer's masks;
same seed, same files; bad input refused before anything is written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
import cv2  # noqa: E402

from breakfast_cli.house.catalog import load_catalog  # noqa: E402
from breakfast_cli.house.household import household_scene_path  # noqa: E402
from breakfast_cli.house.scene import load_scene  # noqa: E402
from breakfast_cli.synthetic.export import captures  # noqa: E402
from breakfast_cli.world.world import open_world  # noqa: E402
from conftest import snapshot  # noqa: E402

CATALOG = load_catalog()


def mask_boxes(mask, bodies: dict[str, int], min_px: int = 150) -> dict[str, tuple[int, int, int, int]]:
    """x0, y0, x1, y1 (exclusive) of every catalog object showing at least min_px pixels."""
    out = {}
    for name, body in bodies.items():
        ys, xs = np.nonzero(mask == body)
        if len(xs) >= min_px:
            out[name] = (xs.min(), ys.min(), xs.max() + 1, ys.max() + 1)
    return out


def read_yolo(d: Path, stem: str, names: list[str]) -> dict[str, tuple[float, float, float, float]]:
    """One image's label file, denormalised to pixel corners."""
    img = cv2.imread(str(d / "images" / f"{stem}.png"))
    h, w = img.shape[:2]
    boxes = {}
    for line in (d / "labels" / f"{stem}.txt").read_text().splitlines():
        cls, cx, cy, bw, bh = line.split()
        cx, cy, bw, bh = float(cx) * w, float(cy) * h, float(bw) * w, float(bh) * h
        assert 0 < bw <= w and 0 < bh <= h
        name = names[int(cls)]
        assert name not in boxes  # one object of each kind
        boxes[name] = (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2)
    return boxes


@pytest.mark.slow
def test_yolo_export_reads_back_against_the_renderers_masks(run, tmp_path, home):
    out = tmp_path / "yolo"
    summary = run.json("perception", "export", "--images", "4", "--format", "yolo", "--out", out, "--seed", "3")
    assert summary["images"] == 4 and summary["boxes"] > 0 and summary["images_per_second"] > 0
    names = (out / "obj.names").read_text().splitlines()
    assert names == CATALOG.names
    import yaml

    data = yaml.safe_load((out / "data.yaml").read_text())
    assert data["nc"] == len(names) and [data["names"][k] for k in range(len(names))] == names
    assert Path(data["path"]) == out.absolute() and (out / data["train"]).is_dir()
    manifest = json.loads((out / "export.json").read_text())
    assert all(c["seed"] % 2 == 0 for c in manifest["captures"])  # training seeds, never perception eval's
    # the same captures rendered again, their label masks against the files on disk
    with open_world(load_scene(household_scene_path("tidy"), CATALOG), CATALOG, seed=3, settle=0) as world:
        checked = 0
        for k, (s, cap) in enumerate(captures(world, 4, 3, "arrangements")):
            stem = f"{k:06d}"
            assert manifest["captures"][k]["seed"] == s
            rgb = cv2.cvtColor(cv2.imread(str(out / "images" / f"{stem}.png")), cv2.COLOR_BGR2RGB)
            assert np.array_equal(rgb, cap.frame.rgb)
            depth = cv2.imread(str(out / "depth" / f"{stem}.png"), cv2.IMREAD_UNCHANGED)
            assert depth.dtype == np.uint16
            assert np.abs(depth / 1000.0 - cap.frame.depth).max() <= 0.0005 + 1e-6  # millimetres
            camera = json.loads((out / "cameras" / f"{stem}.json").read_text())
            assert np.allclose(camera["camera_pose"]["t"], cap.frame.pose.t, atol=1e-6)
            assert camera["intrinsics"]["fx"] == cap.frame.intrinsics.fx
            truth = mask_boxes(cap.frame.label_mask, world.bodies)
            got = read_yolo(out, stem, names)
            assert set(got) == set(truth), (stem, sorted(got), sorted(truth))
            for name, box in truth.items():
                assert np.allclose(got[name], box, atol=0.01), (name, got[name], box)  # 6 decimals of 640 px
                checked += 1
    assert checked == summary["boxes"] and checked >= 10
    assert snapshot(home) == {}  # the store untouched


@pytest.mark.slow
def test_coco_export_of_the_cluttered_household(run, tmp_path):
    out = tmp_path / "coco"
    run("perception", "export", "--images", "2", "--format", "coco", "--household", "cluttered", "--out", out)
    doc = json.loads((out / "instances.json").read_text())
    assert [c["name"] for c in doc["categories"]] == CATALOG.names
    assert [c["id"] for c in doc["categories"]] == list(range(1, len(CATALOG.names) + 1))
    images = {i["id"]: i for i in doc["images"]}
    root = out / doc["info"]["image_root"]  # file_name under the image root, as COCO readers expect
    assert len(images) == 2 and all(Path(i["file_name"]).name == i["file_name"] and (root / i["file_name"]).is_file()
                                    and (out / i["depth_file"]).is_file() for i in images.values())
    assert {"description", "version"} <= set(doc["info"])
    scene = load_scene(household_scene_path("cluttered"), CATALOG)
    with open_world(scene, CATALOG, seed=0, settle=0) as world:
        caps = list(captures(world, 2, 0, "household"))
        distractors_seen = 0
        for k, (_, cap) in enumerate(caps):
            anns = [a for a in doc["annotations"] if a["image_id"] == k + 1]
            truth = mask_boxes(cap.frame.label_mask, world.bodies)
            assert len(anns) == len(truth)
            for a in anns:
                name = CATALOG.names[a["category_id"] - 1]
                x0, y0, x1, y1 = truth[name]
                assert a["bbox"] == [x0, y0, x1 - x0, y1 - y0]
                assert a["area"] == int((cap.frame.label_mask == world.bodies[name]).sum()) <= (x1 - x0) * (y1 - y0)
                assert a["iscrowd"] == 0
            distractors_seen += sum(int((cap.frame.label_mask == b).sum() > 150) for b in world.distractors.values())
    assert distractors_seen > 0  # they were in view, and got no box (no category is a distractor)


@pytest.mark.slow
def test_same_seed_same_files(run, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        run("perception", "export", "--images", "2", "--format", "yolo", "--out", d, "--seed", "7")
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    for rel in files:
        ta, tb = (a / rel).read_bytes(), (b / rel).read_bytes()
        if rel.name == "data.yaml":  # its path is OUT's absolute path
            ta, tb = ta.replace(str(a).encode(), b"OUT"), tb.replace(str(b).encode(), b"OUT")
        assert ta == tb, rel
    c = tmp_path / "c"
    run("perception", "export", "--images", "2", "--format", "yolo", "--out", c, "--seed", "8")
    assert (c / "images" / "000000.png").read_bytes() != (a / "images" / "000000.png").read_bytes()


@pytest.mark.parametrize("args, message", [
    (["--format", "voc"], "unknown --format 'voc'"),
    (["--format", "yolo", "--images", "0"], "--images must be at least 1"),
    (["--format", "yolo", "--images", "-3"], "--images must be at least 1"),
    (["--format", "coco", "--household", "messy"], "unknown household 'messy'"),
    (["--format", "yolo", "--out", "/dev/null/x"], "--out"),
    (["--format", "yolo", "--out", "full"], "is not empty"),
    (["--format", "yolo", "--out", "a_file"], "exists and is not a directory"),
])
def test_bad_export_input(run, args, message, tmp_path, home, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "old.txt").write_text("keep me")
    (tmp_path / "a_file").write_text("x")
    before = sorted(p.name for p in tmp_path.iterdir())
    full = ["perception", "export", "--images", "2", "--out", "new"]
    for opt in ("--images", "--out"):
        if opt in args:
            i = full.index(opt)
            del full[i:i + 2]
    result = run(*full, *args, code=2)
    assert message in result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written, no partial dir
    assert (tmp_path / "full" / "old.txt").read_text() == "keep me"
    assert snapshot(home) == {}


def test_an_interrupted_export_leaves_nothing_at_out(tmp_path):
    from breakfast_cli.synthetic.export import export_dataset

    out = tmp_path / "ds"

    def interrupt():
        raise KeyboardInterrupt

    with open_world(load_scene(household_scene_path("tidy"), CATALOG), CATALOG, seed=0, settle=0) as world:
        with pytest.raises(KeyboardInterrupt):
            export_dataset(world, 3, "yolo", out, progress=interrupt)
    assert list(tmp_path.iterdir()) == []  # neither OUT nor the hidden partial directory


def test_yolo_coordinates_stay_in_the_unit_square_at_the_image_edge():
    """An object cut by the border (its box ends on the last pixel) and a box that overhangs it:
    every YOLO value in [0, 1], the overhang cut off at the edge."""
    from breakfast_cli.synthetic.export import labelled_objects, yolo_line

    w, h = 64, 48
    mask = np.zeros((h, w), dtype=np.int32)
    mask[30:48, 50:64] = 7  # the bottom-right corner
    (obj,) = labelled_objects(mask, {7: "milk"})
    assert obj["truncated"] and obj["box"] == [50, 30, 14, 18]
    for box, right, bottom in ((obj["box"], w, h), ([50, 30, 20, 25], w, h), ([-6, -4, 10, 8], 4, 4)):
        cls, cx, cy, bw, bh = yolo_line(3, box, w, h).split()
        values = [float(v) for v in (cx, cy, bw, bh)]
        assert cls == "3" and all(0.0 <= v <= 1.0 for v in values), values
        assert (cx_right := (values[0] + values[2] / 2) * w) == pytest.approx(right, abs=1e-4), cx_right
        assert (values[1] + values[3] / 2) * h == pytest.approx(bottom, abs=1e-4)
