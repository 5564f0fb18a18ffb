"""Every command's arguments checked before any network or long work (issue 35): `--out ''` is
no current directory, ros-driver reads its scene before reaching for a ROS master, and a
malformed shell-completion request completes to nothing instead of a traceback."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest


@pytest.mark.parametrize("args", [
    ["reproduce", "merge", "SHARD", "--out", ""],
    ["reproduce", "all", "--quick", "--out", ""],
    ["graph", "--out", ""],
    ["memory", "export", "--out", ""],
    ["record", "layout", "--out", ""],
    ["simulate-days", "--days", "1", "--out", ""],
    ["reproduce", "stm-sweep", "--seeds", "0..1", "--plot", ""],
    ["serve", "x", "--sim", "--video", ""],
    ["record", "info", ""],
])
def test_an_empty_path_is_refused_not_the_current_directory(run, tmp_path, monkeypatch, args):
    shard = tmp_path / "s.json"
    shard.write_text("{}")
    monkeypatch.chdir(tmp_path)
    before = sorted(os.listdir(tmp_path))
    err = run(*[str(shard) if a == "SHARD" else a for a in args], code=2).stderr
    assert "must not be empty" in err
    assert sorted(os.listdir(tmp_path)) == before  # no ./results.json, no report started


def test_a_dot_still_means_the_current_directory(run, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    err = run("graph", "--out", ".", code=2).stderr  # '.' is a path like any other: here a directory
    assert "is a directory; give a file name" in err and "must not be empty" not in err


SCENES = {
    "empty": "",
    "not yaml": "tables: [\n",
    "binary": "\x00\x01\x02",
    "alias bomb": "a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
        f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi")),
    "5000 tables": "schema_version: 1\nroom: {size: [6, 5]}\ntables:\n" + "".join(
        f"  - {{name: t{i}, role: kitchen, at: [0, 0], size: [1, 1]}}\n" for i in range(5000)),
    "nan": "schema_version: 1\nroom: {size: [.nan, 5]}\n",
}


@pytest.mark.parametrize("kind", [*SCENES, "missing", "directory", "fifo"])
def test_ros_driver_checks_its_scene_before_the_ros_master(run, tmp_path, monkeypatch, kind):
    monkeypatch.setenv("ROS_MASTER_URI", "http://127.0.0.1:1")  # nothing listens there
    path = tmp_path / "scene.yaml"
    if kind in SCENES:
        path.write_bytes(SCENES[kind].encode("utf-8"))
    elif kind == "directory":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    err = run("ros-driver", "--scene", path, code=2).stderr
    assert str(path) in err and "ROS master" not in err and "master" not in err.lower(), err
    if kind in ("directory", "fifo"):
        assert "no such file" not in err


@pytest.mark.parametrize("cword", ["abc", "", "1.5", "-1", "٣"])
def test_shell_completion_with_a_malformed_cword_completes_to_nothing(cword):
    env = dict(os.environ, _BREAKFAST_COMPLETE="complete_bash", COMP_WORDS="breakfast me", COMP_CWORD=cword)
    proc = subprocess.run([sys.executable, "-m", "breakfast_cli"], capture_output=True, text=True, env=env,
                          timeout=60)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr and proc.stdout.strip() == "", proc.stderr
    env["COMP_CWORD"] = "1"
    proc = subprocess.run([sys.executable, "-m", "breakfast_cli"], capture_output=True, text=True, env=env,
                          timeout=60)
    assert "memory" in proc.stdout.split()  # a good request still completes
