"""Every YAML and JSON file goes through one reader with limits (issue 8, item 1):
deep nesting, alias bombs, huge files, FIFOs and directories where a file should be
give one line naming the file and exit 2, fast, with the store unchanged."""

import json
import os
import time

import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.yamlio import Limits, parse_json, parse_yaml, read_doc
from conftest import snapshot


def deep_yaml(depth: int) -> str:
    return "breakfasts: " + "[" * depth + "]" * depth + "\n"


def alias_bomb(levels: int = 9) -> str:
    text = 'a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, levels + 1):
        text += f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n"
    return text + f"breakfasts: [{{name: x, items: *a{levels}}}]\n"


def deep_json(depth: int) -> str:
    return '{"k": 5, "days": ' + "[" * depth + "]" * depth + "}"


def test_depth_is_checked_on_the_event_stream_before_anything_is_built():
    with pytest.raises(BreakfastError, match="f.yaml: nested deeper than 64 levels"):
        parse_yaml(deep_yaml(100), "f.yaml")
    assert parse_yaml(deep_yaml(10), "f.yaml") == {"breakfasts": [[[[[[[[[[]]]]]]]]]]}


def test_an_alias_bomb_fails_in_milliseconds():
    t0 = time.perf_counter()
    with pytest.raises(BreakfastError, match="nodes once aliases are expanded"):
        parse_yaml(alias_bomb(), "bomb.yaml")
    assert time.perf_counter() - t0 < 1.0
    # a few honest aliases are fine
    assert parse_yaml("a: &x [milk]\nb: *x\n", "ok.yaml") == {"a": ["milk"], "b": ["milk"]}


def test_recursive_alias_and_unreadable_values():
    with pytest.raises(BreakfastError, match="recursive alias"):
        parse_yaml("a: &a [*a]\n", "r.yaml")
    with pytest.raises(BreakfastError, match="a value cannot be read"):
        parse_yaml("k: " + "9" * 5000, "big-int.yaml")
    with pytest.raises(BreakfastError, match="could not determine a constructor"):
        parse_yaml("!!python/object:os.system x", "tag.yaml")


def test_json_limits():
    with pytest.raises(BreakfastError, match="s.json: nested deeper than"):
        parse_json(deep_json(50_000), "s.json")
    with pytest.raises(BreakfastError, match="s.json: nested deeper than 64"):
        parse_json(deep_json(100), "s.json")
    with pytest.raises(BreakfastError, match="not valid JSON"):
        parse_json('{"k": NaN}', "s.json")
    with pytest.raises(BreakfastError, match="larger than 10 bytes"):
        parse_json("[" + "1," * 20 + "1]", "s.json", Limits(max_bytes=10))


def test_files_that_are_not_regular_files(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    t0 = time.perf_counter()
    with pytest.raises(BreakfastError, match="not a regular file"):
        read_doc(fifo)  # would block forever on a plain open()
    assert time.perf_counter() - t0 < 1.0
    (tmp_path / "dir.yaml").mkdir()
    with pytest.raises(BreakfastError, match="is a directory"):
        read_doc(tmp_path / "dir.yaml")
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    with pytest.raises(BreakfastError, match="loop.yaml: cannot open"):
        read_doc(tmp_path / "loop.yaml")
    (tmp_path / "bin.yaml").write_bytes(b"\x00\xff\xfe binary")
    with pytest.raises(BreakfastError, match="bin.yaml: not UTF-8"):
        read_doc(tmp_path / "bin.yaml")
    big = tmp_path / "big.json"
    big.write_text("[" + "0," * 100 + "0]")
    with pytest.raises(BreakfastError, match="big.json: larger than 64 bytes"):
        read_doc(big, Limits(max_bytes=64))


MEMORY_READERS = [["memory", "list"], ["teach", "porridge", "--items", "milk,bowl,spoon"], ["serve"],
                  ["surprise", "--seed", "0"], ["memory", "forget", "fruit-plate"]]
STM_READERS = [["serve"], ["stm", "show"], ["eat", "fruit-plate"]]
STORE_FAULTS = [
    *[("memory.yaml", deep_yaml(50_000), "memory.yaml: ", a) for a in MEMORY_READERS],
    *[("memory.yaml", alias_bomb(), "aliases are expanded", a) for a in MEMORY_READERS],
    *[("stm.json", deep_json(50_000), "stm.json: nested deeper", a) for a in STM_READERS],
]


@pytest.mark.parametrize("filename, text, message, args", STORE_FAULTS,
                         ids=[f"{f}-{m[:12]}-{' '.join(a)}" for f, _, m, a in STORE_FAULTS])
def test_hostile_store_files_give_one_line_and_exit_2(run, taught, filename, text, message, args):
    run("serve", "fruit-plate")
    (taught / filename).write_text(text)
    before = snapshot(taught)
    t0 = time.perf_counter()
    result = run(*args, code=2)
    assert message in result.stderr
    assert time.perf_counter() - t0 < 5
    assert snapshot(taught) == before


def test_every_input_file_kind_goes_through_the_reader(run, taught, tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text(alias_bomb())
    deep = tmp_path / "deep.yaml"
    deep.write_text("objects: " + deep_yaml(200))
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path in (bomb, deep, fifo):
        assert str(path) in run("teach", "--from-file", path, code=2).stderr
        assert str(path) in run("--catalog", path, "memory", "list", code=2).stderr
        assert str(path) in run("--scene", path, "serve", "fruit-plate", code=2).stderr


def test_camera_and_model_files_go_through_the_reader(run, tmp_path):
    rgb = tmp_path / "rgb.png"
    import cv2
    import numpy as np

    cv2.imwrite(str(rgb), np.zeros((480, 640, 3), np.uint8))
    cam = tmp_path / "cam.json"
    cam.write_text(deep_json(50_000))
    depth = tmp_path / "depth.npy"
    np.save(depth, np.ones((480, 640), np.float32))
    r = run("teach", "x", "--image", rgb, "--depth", depth, "--camera", cam, code=2)
    assert "cam.json: nested deeper" in r.stderr
    cam.write_text(json.dumps({"intrinsics": {"width": 640, "height": 480, "fx": float("nan"), "fy": 1},
                               "camera_pose": {"R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 1]}}))
    assert "cam.json: not valid JSON" in run("teach", "x", "--image", rgb, "--depth", depth, "--camera", cam, code=2).stderr
    cam.write_text(json.dumps({"intrinsics": {"width": 640, "height": 480, "fx": 500, "fy": 500},
                               "camera_pose": {"R": [[2, 0, 0], [0, 1, 0], [0, 0, 1]], "t": [0, 0, 1]}}))
    assert "not a camera file" in run("teach", "x", "--image", rgb, "--depth", depth, "--camera", cam, code=2).stderr
    model = tmp_path / "model"
    model.mkdir()
    (model / "model.json").write_text(deep_json(50_000))
    (model / "rtrees.yml.gz").write_bytes(b"")
    r = run("perception", "eval", "--images", "1", "--model-dir", model, code=2)
    assert "model.json is corrupt (nested deeper" in r.stderr and "perception train" in r.stderr
    (model / "model.json").write_text(json.dumps({"format": 1, "classes": ["milk"], "offsets": {"milk": [1e300, 0, 0]}}))
    assert "corrupt" in run("perception", "eval", "--images", "1", "--model-dir", model, code=2).stderr


def test_a_png_whose_chunk_lies_about_its_length_never_reaches_opencv(tmp_path):
    """Found by bench_fuzz: one flipped byte made IDAT claim 3 GB, and OpenCV 4.14 spent 12-15 s on
    the 185-byte file.  The chunk walk refuses it at once."""
    import struct
    import zlib

    import cv2

    from breakfast_cli.perception.image_io import decode_image

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    good = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 4, 4, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(b"\x00" + b"\x80" * 12 + (b"\x00" + b"\x80" * 12) * 3)) + chunk(b"IEND", b"")
    path = tmp_path / "x.png"
    path.write_bytes(good)
    assert decode_image(path, cv2.IMREAD_COLOR, "--image").shape == (4, 4, 3)
    bad = bytearray(good)
    bad[33:37] = struct.pack(">I", 3_003_121_792)  # IDAT's length
    path.write_bytes(bytes(bad))
    t0 = time.perf_counter()
    with pytest.raises(BreakfastError, match="corrupt PNG: chunk b'IDAT' claims 3003121792 bytes"):
        decode_image(path, cv2.IMREAD_COLOR, "--image")
    assert time.perf_counter() - t0 < 1


def test_a_scene_object_whose_table_is_a_mapping(run, taught, tmp_path):
    """Found by bench_fuzz (file: scene, 1 of 1,000): `table: {…}` raised TypeError (unhashable)."""
    from breakfast_cli.house.resources import DEFAULT_SCENE

    scene = tmp_path / "scene.yaml"
    scene.write_text(DEFAULT_SCENE.read_text().replace("banana:        {table: kitchen-2,",
                                                       "banana:        {table: {a: 1},"))
    assert "object 'banana': 'table' must name one of" in run("--scene", scene, "serve", "fruit-plate", code=2).stderr
