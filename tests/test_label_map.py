"""--label-map: a stock 80-class COCO detector (a tiny Darknet model built here) used through the
built-in coco map or a YAML map; unmapped classes dropped; bad maps refused in one line."""

from __future__ import annotations

import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
import cv2  # noqa: E402
import numpy as np  # noqa: E402

from breakfast_cli.base.errors import BreakfastError  # noqa: E402
from breakfast_cli.house.catalog import load_catalog  # noqa: E402
from breakfast_cli.perception.detector import load_detector  # noqa: E402
from conftest import snapshot  # noqa: E402
from test_perception import build_tiny_darknet  # noqa: E402

CATALOG = load_catalog()

def coco_names() -> tuple[str, ...]:
    """Darknet's stock coco.names (80, in its order), multi-word ones ("traffic light") kept whole."""
    words = ("person bicycle car motorbike aeroplane bus train truck boat traffic_light fire_hydrant stop_sign "
             "parking_meter bench bird cat dog horse sheep cow elephant bear zebra giraffe backpack umbrella "
             "handbag tie suitcase frisbee skis snowboard sports_ball kite baseball_bat baseball_glove skateboard "
             "surfboard tennis_racket bottle wine_glass cup fork knife spoon bowl banana apple sandwich orange "
             "broccoli carrot hot_dog pizza donut cake chair sofa pottedplant bed diningtable toilet tvmonitor "
             "laptop mouse remote keyboard cell_phone microwave oven toaster sink refrigerator book clock vase "
             "scissors teddy_bear hair_drier toothbrush").split()
    names = tuple(w.replace("_", " ") for w in words)
    assert len(names) == 80
    return names


def red_square() -> np.ndarray:
    img = np.zeros((240, 320, 3), np.uint8)
    img[60:140, 200:280] = (230, 20, 20)  # RGB: what the tiny net calls 'apple'
    return img


def stock(tmp_path, fires="apple") -> tuple[str, str]:
    """(detector spec, names path) of a tiny 80-class Darknet model whose red-pixel class is `fires`."""
    names = coco_names()
    spec = build_tiny_darknet(tmp_path, classes=names)
    if fires != "apple":  # move the firing class: rebuild with the names swapped, then restore the file
        swapped = list(names)
        i, j = swapped.index("apple"), swapped.index(fires)
        swapped[i], swapped[j] = swapped[j], swapped[i]
        build_tiny_darknet(tmp_path, classes=tuple(swapped))
        (tmp_path / "tiny.names").write_text("\n".join(names) + "\n")
    return spec, str(tmp_path / "tiny.names")


def test_stock_coco_names_need_a_label_map(tmp_path):
    spec, _ = stock(tmp_path)
    with pytest.raises(BreakfastError, match="not in the catalog"):
        load_detector(spec, CATALOG)
    det = load_detector(spec, CATALOG, label_map="coco")
    dets = det.detect(red_square())
    assert dets and {d.label for d in dets} == {"apple"}
    x, y, w, h = dets[0].box
    assert 195 <= x + w / 2 <= 285 and 55 <= y + h / 2 <= 145


def test_unmapped_classes_are_dropped(tmp_path):
    spec, _ = stock(tmp_path, fires="sports ball")  # no catalog object: not in the coco map
    assert load_detector(spec, None).detect(red_square())  # the net does see it...
    assert load_detector(spec, CATALOG, label_map="coco").detect(red_square()) == []  # ...and it is dropped


def test_a_yaml_map_renames_and_drops(tmp_path):
    spec, _ = stock(tmp_path)
    m = tmp_path / "map.yaml"
    m.write_text("apple: orange\nwine glass: glass\n")
    dets = load_detector(spec, CATALOG, label_map=str(m)).detect(red_square())
    assert dets and {d.label for d in dets} == {"orange"}
    m.write_text("cup: cup\n")  # apple not in the map
    assert load_detector(spec, CATALOG, label_map=str(m)).detect(red_square()) == []


def test_teach_from_an_image_with_a_stock_detector(run, tmp_path, home):
    spec, _ = stock(tmp_path)
    img = tmp_path / "red.png"
    cv2.imwrite(str(img), cv2.cvtColor(red_square(), cv2.COLOR_RGB2BGR))
    doc = run.json("teach", "fruit", "--image", img, "--detector", spec, "--label-map", "coco")
    assert doc["seen"] == ["apple"]
    assert [b["items"] for b in run.json("memory", "list")] == [["apple"]]


@pytest.mark.parametrize("map_text, message", [
    ("apple: toaster\n", "'toaster' is not in the catalog"),
    ("apple: aple\n", "did you mean 'apple'"),
    ("apple: [orange\n", "map.yaml"),  # does not parse
    ("- apple\n- orange\n", "expected a mapping"),
    ("apple: 3\n", "is not two names"),
    ("apple:\n", "is not two names"),
    ("", "expected a mapping"),
    ("apel: apple\n", "class 'apel' is not in the names file"),
    (None, "no such file"),
])
def test_bad_label_maps(run, tmp_path, home, map_text, message):
    spec, _ = stock(tmp_path)
    img = tmp_path / "red.png"
    cv2.imwrite(str(img), cv2.cvtColor(red_square(), cv2.COLOR_RGB2BGR))
    m = tmp_path / "map.yaml"
    if map_text is not None:
        m.write_text(map_text)
    run("teach", "--items", "milk,cup", "first")  # a store with something in it
    before = snapshot(home)
    result = run("teach", "fruit", "--image", img, "--detector", spec, "--label-map", m, code=2)
    assert message in result.stderr
    assert snapshot(home) == before


@pytest.mark.parametrize("args, message", [
    (["teach", "x", "--items", "milk", "--label-map", "coco"], "--label-map goes with --image or --sim-place"),
    (["capture", "--out", "cap", "--label-map", "coco"], "--label-map goes with --detector darknet"),
    (["capture", "--out", "cap", "--detector", "builtin", "--label-map", "coco"], "goes with --detector"),
])
def test_label_map_needs_a_yolo_detector(run, args, message, tmp_path, home, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run(*args, code=2)
    assert message in result.stderr
    assert not (tmp_path / "cap").exists() and snapshot(home) == {}
