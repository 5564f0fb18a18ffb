"""Every numeric option and output path is checked before anything runs (issue 8, item 2).
The issue's reproducers: one line, exit 2, fast, the store unchanged."""

import os
import sys
import time

import pytest

from breakfast_cli.base import outputs
from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line import support as cs
from conftest import snapshot

LONG = "x" * 300
REPRODUCERS = [
    (["surprise", "--seed", "-1"], "--seed must be a whole number from 0 to 4294967295"),
    (["serve", "fruit-plate", "--sim", "--seed", "-1"], "--seed must be"),
    (["teach", "X", "--sim-place", "milk,cup", "--seed", "-5"], "--seed must be"),
    (["simulate-days", "--sim", "--seeds", "-1..-1"], "each seed of --seeds"),
    (["reproduce", "creativity", "--seeds", "-1..0"], "each seed of --seeds"),
    (["reproduce", "creativity-loo", "--samples", "2147483648"], "--samples must be at most 1000000"),
    (["reproduce", "creativity-loo", "--samples", "99999999999999999999"], "--samples must be at most 1000000"),
    (["reproduce", "creativity", "--seeds", "0..99999999999"], "each seed of --seeds"),
    (["reproduce", "creativity", "--seeds", "0..999999"], "holds 1000000 seeds; at most 10000"),
    (["graph", "--out", LONG], "longer than 255 bytes"),
    (["serve", "fruit-plate", "--sim", "--video", "é" * 200], "longer than 255 bytes"),  # 400 bytes, not OSError
    (["simulate-days", "--sim", "--video", "é" * 200], "longer than 255 bytes"),
    (["serve", "fruit-plate", "--sim", "--captures", "/proc/breakfast-x"], "--captures /proc/breakfast-x: cannot write"),
    (["serve", "fruit-plate", "--sim", "--captures", "/dev/null/x"], "/dev/null is not a directory"),
    (["simulate-days", "--days", "99999999999999999999"], "--days must be at most 365"),
    (["simulate-days", "--sim", "--seeds", "0..5000"], "at most 1000"),
    (["simulate-days", "--stm-days", "100000"], "at most 365 days"),
    (["simulate-days", "--workers", "1000"], "--workers must be at most 64"),
    (["surprise", "--count", "100000"], "--count must be at most 1000"),
    (["surprise", "--jitter", "nan"], "--jitter must be a finite number"),
    (["surprise", "--jitter", "1e9"], "--jitter must be a finite number from 0 to 100"),
    (["reproduce", "creativity-sweep", "--jitters", ",".join(["0.1"] * 101)], "at most 100"),
    (["reproduce", "creativity-sweep", "--loo-samples", "0"], "--loo-samples must be"),
    (["reproduce", "creativity-sweep", "--plot", "/dev/null/x.png"], "does not exist"),
    (["reproduce", "table1", "--seeds", "0..1000"], "at most 1000"),
    (["reproduce", "all", "--out", "/dev/null/x"], "/dev/null is not a directory"),
    (["perception", "train", "--images", "10000000"], "--images must be at most 10000"),
    (["perception", "train", "--model-dir", "/proc/x"], "--model-dir /proc/x: cannot write"),
    (["capture", "--views", "0", "--out", "x"], "--views must be"),
    (["memory", "export", "--out", "/"], "is a directory"),
    (["--home", "", "memory", "list"], "--home must not be empty"),
    (["--catalog", "", "memory", "list"], "--catalog must not be empty"),
]


@pytest.mark.parametrize("args, message", REPRODUCERS, ids=[" ".join(a)[:60] for a, _ in REPRODUCERS])
def test_reproducer_is_refused_before_anything_runs(run, taught, args, message):
    run("serve", "fruit-plate")
    before = snapshot(taught)
    t0 = time.perf_counter()
    result = run(*args, code=2)
    assert message in result.stderr
    assert time.perf_counter() - t0 < 5  # long before any simulation could have run
    assert snapshot(taught) == before


def test_captures_an_existing_file_is_refused_up_front(run, taught, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "exists and is not a directory" in run("serve", "fruit-plate", "--sim", "--captures", blocker, code=2).stderr
    assert "exists and is not a directory" in run("surprise", "--sim", "--captures", blocker, code=2).stderr
    assert "exists and is not a directory" in run("simulate-days", "--sim", "--captures", blocker, code=2).stderr


def test_upper_edges_are_accepted(run, taught):
    assert run.json("surprise", "--seed", str(cs.MAX_SEED))["items"]
    run("reproduce", "creativity", "--preset", "paper-7", "--seeds", f"{cs.MAX_SEED}..{cs.MAX_SEED}", "--samples", "5")


def test_validators():
    assert cs.check_seed(None) is None and cs.check_seed(0) == 0
    for bad in (-1, cs.MAX_SEED + 1, True, 1.5):
        with pytest.raises(BreakfastError, match="--robot-seed must be"):
            cs.check_seed(bad, "--robot-seed")
    assert cs.check_count("--shard", 3, 8) == 3
    with pytest.raises(BreakfastError, match="--shard must be at most 8 \\(got 9\\)"):
        cs.check_count("--shard", 9, 8)
    with pytest.raises(BreakfastError, match="at least 1"):
        cs.check_count("--shard", 0, 8)
    assert cs.parse_seed_range("0..4") == [0, 1, 2, 3, 4]
    assert cs.parse_seed_range("3") == [3] and cs.parse_seed_range("1,5,7") == [1, 5, 7]
    with pytest.raises(BreakfastError, match="at most 3"):
        cs.parse_seed_range("0..3", cap=3)
    for bad in ("", "a..b", "1..", "..", "nan", "1,,2", "5..1"):
        with pytest.raises(BreakfastError, match="must look like"):
            cs.parse_seed_range(bad)
    with pytest.raises(BreakfastError, match="finite"):
        cs.check_float("--x", float("inf"), 0, 1)


def test_output_validators(tmp_path):
    assert outputs.check_output_dir(tmp_path / "a" / "b", "--video-dir") == tmp_path / "a" / "b"
    assert not (tmp_path / "a").exists()  # checking creates nothing
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "f").write_text("x")
    with pytest.raises(BreakfastError, match="exists and is not a directory"):
        outputs.check_output_dir(tmp_path / "f", "--captures")
    with pytest.raises(BreakfastError, match="is not a directory"):
        outputs.check_output_dir(tmp_path / "f" / "sub", "--captures")
    assert outputs.check_output_file(tmp_path / "f", "--video") == tmp_path / "f"
    assert outputs.check_output_file(tmp_path / "new.mp4", "--video") == tmp_path / "new.mp4"
    with pytest.raises(BreakfastError, match="does not exist"):
        outputs.check_output_file(tmp_path / "no" / "x.mp4", "--video")
    with pytest.raises(BreakfastError, match="is a directory"):
        outputs.check_output_file(tmp_path, "--video")
    with pytest.raises(BreakfastError, match="longer than 255 bytes"):
        outputs.check_output_file(tmp_path / ("é" * 200), "--video")  # 400 bytes in UTF-8
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    t0 = time.perf_counter()
    with pytest.raises(BreakfastError, match="a FIFO that no one reads"):
        outputs.check_output_file(fifo, "--out")  # opened without blocking, never replaced
    assert time.perf_counter() - t0 < 1


@pytest.mark.skipif(os.geteuid() == 0 or sys.platform == "win32", reason="root writes anywhere")
def test_read_only_directory_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    with pytest.raises(BreakfastError, match="cannot write"):
        outputs.check_output_dir(ro / "x", "--captures")
