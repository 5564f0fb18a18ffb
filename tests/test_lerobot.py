"""--lerobot: every simulated setup as a LeRobot v3.0 episode, checked with third-party readers
(pyarrow for every parquet, PyAV for every video, Hugging Face `datasets` for the data files)."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from tests_support import require_extra

from conftest import refused_before_any_run

pa = require_extra("pyarrow", "lerobot")
pq = require_extra("pyarrow.parquet", "lerobot")
av = require_extra("av", "lerobot")

from breakfast_cli.recording import lerobot_format as fmt  # noqa: E402
from breakfast_cli.recording.lerobot_dataset import JOURNAL, append_episodes, recover  # noqa: E402
from breakfast_cli.recording.lerobot_stage import StagedEpisode, episode_labels  # noqa: E402
from breakfast_cli.recording.lerobot_video import dequantize_depth_mm, quantize_depth_mm  # noqa: E402


def fake_stage(where: Path, n: int, seed: int, tasks=("set the breakfast milk: pick milk from kitchen-1",)) -> Path:
    """A staged episode as world/lerobot_recorder.py leaves one, from made-up rows and frames."""
    rng = np.random.default_rng(seed)
    stage = StagedEpisode(where)
    for i in range(n):
        img = np.full((fmt.HEIGHT, fmt.WIDTH, 3), (i * 20) % 256, dtype=np.uint8)
        dep = np.full((fmt.HEIGHT, fmt.WIDTH), 800 + 10 * i, dtype=np.uint16)
        stage.add(img, dep, rng.normal(size=len(fmt.STATE_NAMES)).astype(np.float32),
                  rng.normal(size=len(fmt.ACTION_NAMES)).astype(np.float32), tasks[i % len(tasks)])
    outcome = {"correct": seed % 2 == 0, "objects": [{"item": "milk", "delivered": True, "pe": False, "me": seed % 2 == 1,
                                                      "ge": False, "user_fetch": False, "pose_error_m": 0.01}],
               "robot": {"kind": "ideal", "household": "tidy"}}
    stage.write(episode_labels(outcome, {"seed": seed, "day": 1, "kind": "setup"}, "made up"))
    return where


def read_dataset(root: Path) -> dict:
    """Everything through pyarrow and PyAV, as a user without LeRobot reads it."""
    info = json.loads((root / "meta/info.json").read_text())
    data = pq.read_table(sorted(root.glob("data/chunk-*/file-*.parquet"))).to_pylist()
    episodes = pq.read_table(sorted(root.glob("meta/episodes/chunk-*/file-*.parquet"))).to_pylist()
    tasks = pq.read_table(root / "meta/tasks.parquet").to_pylist()
    videos = {}
    for key in fmt.VIDEO_KEYS:
        frames = []
        for path in sorted((root / "videos" / key).glob("chunk-*/file-*.mp4")):
            with av.open(str(path)) as c:
                frames += [(float(f.time), f.to_ndarray()) for f in c.decode(video=0)]
        videos[key] = frames
    return {"info": info, "data": data, "episodes": episodes, "tasks": tasks, "videos": videos,
            "stats": json.loads((root / "meta/stats.json").read_text())}


def check_consistent(ds: dict) -> None:
    """The invariants LeRobot's reader relies on."""
    info, data, episodes = ds["info"], ds["data"], ds["episodes"]
    assert info["codebase_version"] == "v3.0" and info["fps"] == fmt.FPS
    assert info["total_episodes"] == len(episodes) and info["total_frames"] == len(data)
    assert [r["index"] for r in data] == list(range(len(data)))
    task_ids = {t["task"]: t["task_index"] for t in ds["tasks"]}
    assert sorted(task_ids.values()) == list(range(info["total_tasks"]))
    for e, ep in enumerate(episodes):
        assert ep["episode_index"] == e
        rows = data[ep["dataset_from_index"]:ep["dataset_to_index"]]
        assert len(rows) == ep["length"] and {r["episode_index"] for r in rows} == {e}
        assert [r["frame_index"] for r in rows] == list(range(ep["length"]))
        assert np.allclose([r["timestamp"] for r in rows], np.arange(ep["length"]) / fmt.FPS)
        assert {r["task_index"] for r in rows} <= {task_ids[t] for t in ep["tasks"]}
        for key in fmt.VIDEO_KEYS:  # one decoded frame per row, where the episode's timestamps say
            lo, hi = ep[f"videos/{key}/from_timestamp"], ep[f"videos/{key}/to_timestamp"]
            times = [t for t, _ in ds["videos"][key] if lo - 1e-6 <= t < hi - 1e-6]
            assert len(times) == ep["length"] and np.isclose(hi - lo, ep["length"] / fmt.FPS)
    for key in fmt.VIDEO_KEYS:
        assert len(ds["videos"][key]) == len(data)
    assert ds["stats"]["observation.state"]["count"] == [len(data)]
    assert len(ds["stats"]["observation.state"]["mean"]) == len(fmt.STATE_NAMES)


def test_depth_codes_give_the_millimetres_back():
    mm = np.array([[0, 300, 800, 1500, 4000, 9000]], dtype=np.uint16)
    back = dequantize_depth_mm(quantize_depth_mm(mm))
    valid = mm > 0
    # a 12-bit logarithmic code is a few mm wide at the head camera's ranges
    assert np.all(np.abs(back[valid] - mm[valid]) <= 0.004 * mm[valid] + 2.0)


def test_two_appends_keep_the_indices_consistent(tmp_path):
    root = tmp_path / "ds"
    first = append_episodes(root, [fake_stage(tmp_path / "s0", 7, 0), fake_stage(tmp_path / "s1", 4, 1)])
    assert (first["episodes_added"], first["first_episode_index"], first["frames"]) == (2, 0, 11)
    second = append_episodes(root, [fake_stage(tmp_path / "s2", 5, 2, tasks=("a new task", "set the breakfast milk: "
                                                                               "pick milk from kitchen-1"))])
    assert (second["first_episode_index"], second["episodes"], second["frames"]) == (2, 3, 16)
    ds = read_dataset(root)
    check_consistent(ds)
    assert [t["task"] for t in sorted(ds["tasks"], key=lambda t: t["task_index"])] == [
        "set the breakfast milk: pick milk from kitchen-1", "a new task"]  # an old task keeps its index
    # each episode's tasks, as LeRobot lists them, and a row's task_index names one of them
    assert ds["episodes"][2]["tasks"] == ["a new task", "set the breakfast milk: pick milk from kitchen-1"]
    # the outcome labels are per episode, beside LeRobot's columns, never in a row
    assert [e["labels/correct"] for e in ds["episodes"]] == [True, False, True]
    assert ds["episodes"][1]["labels/me"] == [True]
    assert not any(k.startswith("labels") for k in ds["data"][0])
    # the third episode's depth frames decode to what was staged (800 + 10 i mm)
    depth = [a for t, a in ds["videos"][fmt.HEAD_DEPTH]][11:]
    assert np.allclose([dequantize_depth_mm(a).mean() for a in depth], 800 + 10 * np.arange(5), atol=1.0)  # lossless
    # aggregated stats are the count-weighted mean of the episodes'
    means = [np.array(e["stats/action/mean"]) for e in ds["episodes"]]
    assert np.allclose(ds["stats"]["action"]["mean"], (7 * means[0] + 4 * means[1] + 5 * means[2]) / 16, atol=1e-6)
    assert ds["stats"][fmt.HEAD]["count"] == [16 * fmt.HEIGHT * fmt.WIDTH]


def test_hugging_face_datasets_loads_the_data_files(tmp_path):
    datasets = require_extra("datasets", "test")
    root = tmp_path / "ds"
    append_episodes(root, [fake_stage(tmp_path / "s0", 6, 0)])
    data = datasets.load_dataset("parquet", data_files=str(root / "data/*/*.parquet"), split="train",
                                 cache_dir=str(tmp_path / "cache"))
    assert len(data) == 6 and len(data[0]["observation.state"]) == len(fmt.STATE_NAMES)
    eps = datasets.load_dataset("parquet", data_files=str(root / "meta/episodes/*/*.parquet"), split="train",
                                cache_dir=str(tmp_path / "cache"))
    assert eps[0]["length"] == 6 and eps[0]["labels/correct"] is True


def test_an_interrupted_append_leaves_no_half_written_episode(tmp_path, monkeypatch):
    import breakfast_cli.recording.lerobot_dataset as dataset

    root = tmp_path / "ds"
    append_episodes(root, [fake_stage(tmp_path / "s0", 5, 0)])
    before = {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}

    def crash(*_):
        raise KeyboardInterrupt  # after the files are built, before the commit list exists

    monkeypatch.setattr(dataset, "_fsync", crash)
    with pytest.raises(KeyboardInterrupt):
        append_episodes(root, [fake_stage(tmp_path / "s1", 5, 1)])
    monkeypatch.undo()
    assert (root / JOURNAL).is_dir()  # what the crash left; the index is untouched
    recover(root)
    assert {p: p.read_bytes() for p in root.rglob("*") if p.is_file()} == before
    summary = append_episodes(root, [fake_stage(tmp_path / "s2", 3, 2)])
    assert (summary["episodes"], summary["frames"]) == (2, 8)
    check_consistent(read_dataset(root))


def test_a_committed_append_is_finished_by_the_next(tmp_path, monkeypatch):
    import breakfast_cli.recording.lerobot_dataset as dataset

    root = tmp_path / "ds"
    append_episodes(root, [fake_stage(tmp_path / "s0", 5, 0)])
    monkeypatch.setattr(dataset, "recover", lambda root: None)  # the rename step never ran
    dataset.append_episodes(root, [fake_stage(tmp_path / "s1", 4, 1)])
    monkeypatch.undo()
    assert (root / JOURNAL / "COMMIT").is_file()
    assert json.loads((root / "meta/info.json").read_text())["total_episodes"] == 1
    summary = append_episodes(root, [])  # any later append (or check) finishes it first
    assert (summary["episodes"], summary["frames"]) == (2, 9) and not (root / JOURNAL).exists()
    check_consistent(read_dataset(root))


@pytest.fixture
def milk_home(run, home):
    run("teach", "just-milk", "--items", "milk")
    return home


BAD = [
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/not-a-dataset"], "not a LeRobot dataset"),
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/a-file"], "exists and is not a directory"),
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/a-file/ds"], "is not a directory"),
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/fps30"], "its fps is 30"),
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/other-features"], "its features differ"),
    (["serve", "just-milk", "--sim", "--lerobot", "{tmp}/v21"], "codebase_version 'v2.1'"),
    (["serve", "just-milk", "--lerobot", "{tmp}/ds"], "--lerobot needs --sim"),
    (["surprise", "--lerobot", "{tmp}/ds"], "--lerobot needs --sim"),
    (["surprise", "--sim", "--lerobot", "{tmp}/not-a-dataset"], "not a LeRobot dataset"),
    (["simulate-days", "--sim", "--days", "1", "--lerobot", "{tmp}/fps30"], "its fps is 30"),
    (["simulate-days", "--days", "1", "--lerobot", "{tmp}/ds"], "need --sim"),
    (["simulate-days", "--sim", "--days", "1", "--lerobot", "{tmp}/ds", "--shard", "1/2", "--out", "{tmp}/s.json"],
     "--lerobot goes without --shard"),
    (["reproduce", "all", "--lerobot", "{tmp}/not-a-dataset", "--robot", "ideal", "--household", "tidy"],
     "not a LeRobot dataset"),
    (["record", "export", "{tmp}/missing.mcap", "--lerobot", "{tmp}/ds"], "no such recording"),
    (["record", "export", "{tmp}/a-file", "--lerobot", "{tmp}/ds"], "not a readable MCAP file"),
    (["record", "export", "{tmp}/a-file", "--lerobot", "{tmp}/not-a-dataset"], "not a LeRobot dataset"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_bad_lerobot_input_is_one_line_before_any_run(run, milk_home, tmp_path, monkeypatch, args, message):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a-file").write_text("not a directory")
    (out / "not-a-dataset").mkdir()
    (out / "not-a-dataset" / "notes.txt").write_text("someone's files")
    for name, change in (("fps30", {"fps": 30}), ("other-features", {"features": {"action": {}}}),
                         ("v21", {"codebase_version": "v2.1"})):
        (out / name / "meta").mkdir(parents=True)
        (out / name / "meta" / "info.json").write_text(json.dumps({**fmt.new_info(), **change}))
    refused_before_any_run(run, milk_home, out, monkeypatch, args, message)


def test_missing_extra_is_one_line_naming_it(run, milk_home, tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_av(name, *a, **k):
        if name == "av":
            raise ImportError("no av")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_av)
    err = run("serve", "just-milk", "--sim", "--lerobot", tmp_path / "ds", code=2).stderr
    assert "pip install 'breakfast-cli[lerobot]'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "ds").exists()


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and not p.name.startswith(".")}


@pytest.mark.slow
def test_serve_sim_writes_an_episode_of_the_robots_own_view(run, milk_home, tmp_path):
    root = tmp_path / "ds"
    args = ("serve", "just-milk", "--sim", "--seed", "3", "--robot", "ideal")
    served = run.json(*args, "--lerobot", root)
    plain = run.json(*args)  # the next day, the same setup: watching changed nothing
    keep = lambda d: {k: v for k, v in d.items() if k in ("correct", "objects", "sim_seconds")}  # noqa: E731
    assert keep(served) == keep(plain)
    assert served["lerobot"]["episodes_added"] == 1 and served["lerobot"]["frames"] > 10
    ds = read_dataset(root)
    check_consistent(ds)
    ep = ds["episodes"][0]
    assert ep["labels/correct"] == served["correct"] and ep["labels/items"] == ["milk"]
    assert ep["labels/pe"] == [o["pe"] for o in served["objects"]]
    # the frames follow the sim at FPS, and the mind's steps are the tasks
    assert abs(ep["length"] / fmt.FPS - served["sim_seconds"]) < 2.0
    tasks = {t["task"] for t in ds["tasks"]}
    assert any(t.startswith("set the breakfast milk: pick milk from ") for t in tasks), tasks
    state = np.array([r["observation.state"] for r in ds["data"]])
    action = np.array([r["action"] for r in ds["data"]])
    assert np.ptp(state[:, fmt.STATE_NAMES.index("base.x_m")]) > 0.5  # it drove
    assert np.any(action[:, fmt.ACTION_NAMES.index("base.linear_mps")] > 0)  # it was told to
    assert np.ptp(state[:, fmt.STATE_NAMES.index("shoulder_lift.pos")]) > 0.1  # the arm moved
    rgb = np.array([a for _, a in ds["videos"][fmt.HEAD][::10]])
    assert rgb.std() > 5  # real pictures, not one colour
    # a second run appends the next episode
    again = run.json(*args, "--lerobot", root)
    assert again["lerobot"]["first_episode_index"] == 1 and again["lerobot"]["episodes"] == 2
    check_consistent(read_dataset(root))


@pytest.mark.slow
def test_simulate_days_gives_the_same_dataset_on_two_workers(milk_home, tmp_path):
    """Run as a user runs it: the `breakfast` executable (its numerics pinned before numpy loads; this
    test process's libm is not, so an in-process run is not the reference)."""
    import subprocess
    import sys

    exe = Path(sys.executable).with_name("breakfast")
    args = [str(exe), "--home", str(milk_home), "simulate-days", "--sim", "--days", "2", "--stm-every", "2",
            "--seeds", "4", "--robot", "ideal", "--json"]
    one, two = tmp_path / "one", tmp_path / "two"
    docs = [json.loads(subprocess.run([*args, *more], check=True, capture_output=True, text=True).stdout)
            for more in (["--workers", "1", "--lerobot", str(one)], ["--workers", "2", "--lerobot", str(two)])]
    assert docs[0]["lerobot"]["episodes"] == 2 and docs[1]["lerobot"]["path"] == str(two)
    assert _files(one) == _files(two)  # byte for byte
    assert not [p for p in one.iterdir() if p.name.startswith(".lerobot-staging")]
    ds = read_dataset(one)
    check_consistent(ds)
    assert [(e["labels/seed"], e["labels/day"]) for e in ds["episodes"]] == [(4, 1), (4, 2)]


def _old_recording(path: Path) -> None:
    """An MCAP file as --record wrote them before it recorded the commands: a step and an outcome."""
    import foxglove
    import foxglove.channels
    from foxglove.messages import Log, LogLevel, Timestamp

    ctx = foxglove.Context()
    writer = foxglove.open_mcap(path, allow_overwrite=True, context=ctx)
    ch = foxglove.channels.LogChannel("/narration", context=ctx)
    ch.log(Log(timestamp=Timestamp(sec=1, nsec=0), level=LogLevel.Info, message="pick milk", name="executor"),
           log_time=10**9)
    writer.write_metadata("outcome", {"json": json.dumps({"correct": True, "objects": []})})
    ch.close()
    writer.close()


def test_record_export_refuses_a_recording_without_commands(run, tmp_path):
    require_extra("foxglove", "record")
    old = tmp_path / "old.mcap"
    _old_recording(old)
    err = run("record", "export", old, "--lerobot", tmp_path / "ds", code=2).stderr
    assert "holds no commands" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "ds").exists()


@pytest.mark.slow
def test_record_export_makes_an_episode_of_a_recording(run, milk_home, tmp_path):
    require_extra("foxglove", "record")
    rec, root = tmp_path / "run.mcap", tmp_path / "ds"
    served = run.json("serve", "just-milk", "--sim", "--seed", "2", "--robot", "ideal", "--record", rec)
    summary = run.json("record", "export", rec, "--lerobot", root)
    assert summary["episodes_added"] == 1 and summary["frames"] > 10
    ds = read_dataset(root)
    check_consistent(ds)
    ep = ds["episodes"][0]
    assert ep["labels/image_source"] == "robot's frames, held" and ep["labels/correct"] == served["correct"]
    # from the robot's first look (its first frame) to the end
    assert 0.5 * served["sim_seconds"] < ep["length"] / fmt.FPS <= served["sim_seconds"] + 0.5
    action = np.array([r["action"] for r in ds["data"]])
    assert np.any(action[:, fmt.ACTION_NAMES.index("base.linear_mps")] > 0)
    assert np.ptp(action[:, fmt.ACTION_NAMES.index("shoulder_lift.target")]) > 0.1


def test_a_failed_run_leaves_no_dataset_and_no_stage(tmp_path):
    from breakfast_cli.recording.lerobot_dataset import staging

    new, old = tmp_path / "new", tmp_path / "old"
    append_episodes(old, [fake_stage(tmp_path / "s0", 3, 0)])
    before = _files(old)
    for root in (new, old):
        with pytest.raises(RuntimeError), staging(root) as stage:
            fake_stage(stage / "setup-001", 2, 1)
            raise RuntimeError("the setup failed")
    assert not new.exists()  # created by this run, nothing appended: gone again
    assert _files(old) == before and not [p for p in old.iterdir() if p.name.startswith(".lerobot-staging")]


def test_body_timers_by_key_run_side_by_side():
    """A video's timer and a dataset's on one body: each at its own interval; stopping one leaves the other."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.world.body import RobotBody
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    with open_world(scene, catalog, seed=0) as world:
        body = RobotBody(world.client, start=scene.robot_start)
        video, rows = [], []
        body.every(0.5, video.append)
        body.every(0.2, rows.append, key="lerobot")
        body.step(int(round(1.0 / body.dt)))
        assert len(video) == 2 and len(rows) == 5
        body.every(None, None)  # the video stops; the dataset's timer goes on
        body.step(int(round(1.0 / body.dt)))
        assert len(video) == 2 and len(rows) == 10
        body.every(None, None, key="lerobot")
        body.step(10)
        assert len(rows) == 10
