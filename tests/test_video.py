"""Videos of runs (--video): frames, inset and caption; MP4; same outcome with and without; bad input.

The runs here set up a one-object breakfast (about 40 simulated s, 80 frames) to stay short.
"""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from conftest import refused_before_any_run, snapshot

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped


@pytest.fixture
def milk_home(run, home):
    run("teach", "just-milk", "--items", "milk")
    return home


def _gif_frames(path):
    from PIL import Image, ImageSequence

    with Image.open(path) as im:
        return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]


def _strip(doc):
    """The outcome without what may differ: timings (wall, CPU) and the video's own facts."""
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items()
                if k not in ("wall_seconds", "median_wall_seconds", "video") and not k.endswith("cpu_seconds")}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def test_compose_puts_the_head_view_in_its_inset_and_a_caption():
    from breakfast_cli.world.recorder import BORDER, CAPTION_H, NO_VIEW, compose, inset_box, shrink_view

    rng = np.random.default_rng(0)
    room = np.full((240, 320, 3), 120, np.uint8)
    head = rng.integers(0, 256, (480, 640, 3), dtype=np.uint8)
    small = shrink_view(head)
    out = compose(room, small, "12.5 s  pick milk")
    assert out.shape == (240, 320, 3)
    x0, y0, x1, y1 = inset_box(320)
    assert np.array_equal(out[y0:y1, x0:x1], small)
    assert (out[y0 - 1, x0 - 1:x1 + 1] == BORDER).all() and (out[y1, x0 - 1:x1 + 1] == BORDER).all()
    # the shrunk view is the head frame area-averaged (its mean survives)
    assert abs(small.astype(float).mean() - head.astype(float).mean()) < 1.0
    bar = out[240 - CAPTION_H:]
    assert (bar > 160).all(axis=2).sum() > 40  # white (antialiased) text on the darkened bar
    assert (bar < 120).all(axis=2).sum() > 0.6 * bar.shape[0] * bar.shape[1]
    outside = np.ones((240, 320), bool)
    outside[y0 - 1:y1 + 1, x0 - 1:x1 + 1] = False
    outside[240 - CAPTION_H:] = False
    assert (out[outside] == 120).all()  # the room view is untouched elsewhere
    empty = compose(room, None, "0.0 s  starting")
    assert (empty[y0:y1, x0:x1] == NO_VIEW).all()


def test_recorder_films_every_half_second_of_stepping_and_moves_nothing(tmp_path):
    """Through the body's own stepping: a frame at the start, one per 0.5 simulated s, one at
    the end; the body ends where it ends without a recorder.  Written as MP4 when the extra is there."""
    from breakfast_cli.recording.video import open_video
    from breakfast_cli.sessions.episode import build_hardware
    from breakfast_cli.world.recorder import Recorder
    from breakfast_cli.world.world import open_world

    def drive(recorder=None):
        with open_world(seed=1) as world:
            body, hw, _, _ = build_hardware(world, "realistic", 1, 0, observers=[recorder] if recorder else ())
            if recorder:
                recorder.attach(world, body)
            body.command_base(0.4, 0.3)
            hw.step(round(1.0 / hw.dt))  # 1 s driving: merged steps cross the interval too
            frame = hw.camera_frame("qvga")
            body.set_joint_targets({"head_pan": 0.4})
            hw.step(round(1.6 / hw.dt))
            info = recorder.finish() if recorder else None
            return body.true_base_pose(), body.encoders(["head_pan", "shoulder_pan"]), frame.rgb, info

    fmt = ".mp4" if _has_ffmpeg() else ".gif"
    rec = Recorder(open_video(tmp_path / f"drive{fmt}"))
    pose_v, joints_v, rgb_v, info = drive(rec)
    pose, joints, rgb, _ = drive()
    assert pose_v == pose and joints_v == joints and np.array_equal(rgb_v, rgb)
    assert info["frames"] == 1 + 5 + 1  # t=0, 0.5 .. 2.5 s, the end (2.6 s)
    path = tmp_path / f"drive{fmt}"
    assert path.stat().st_size == info["bytes"] > 0 and info["format"] == fmt[1:]
    assert not list(tmp_path.glob(".*partial*"))
    if fmt == ".mp4":
        import imageio_ffmpeg

        reader = imageio_ffmpeg.read_frames(str(path))
        meta = next(reader)
        assert tuple(meta["size"]) == (320, 240)
        assert sum(1 for _ in reader) == info["frames"]


def _has_ffmpeg() -> bool:
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.mark.slow
def test_serve_sim_video_gif_has_frames_inset_and_captions(run, milk_home, tmp_path, monkeypatch):
    import os

    from breakfast_cli.world.recorder import NO_VIEW, inset_box

    # the recorder films beside the world, in its driver process: its captions are noted there
    hook, noted = tmp_path / "hook", tmp_path / "captions.txt"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(
        "import breakfast_cli.world.recorder as r\n"
        "real = r.Recorder.caption\n"
        "def caption(self, text):\n"
        f"    open({str(noted)!r}, 'a').write(text + '\\n')\n"
        "    return real(self, text)\n"
        "r.Recorder.caption = caption\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(hook), os.environ.get("PYTHONPATH", "")]))
    path = tmp_path / "run.gif"
    doc = run.json("serve", "just-milk", "--sim", "--seed", "3", "--video", path)
    said = noted.read_text().splitlines()
    film = doc["video"]
    assert film["path"] == str(path) and film["format"] == "gif" and film["bytes"] == path.stat().st_size
    frames = _gif_frames(path)
    assert len(frames) == film["frames"]
    # a frame every 0.5 simulated s, the first and the last
    assert abs(len(frames) - (doc["sim_seconds"] / 0.5 + 2)) <= 2 and len(frames) > 20
    assert all(f.shape == (240, 320, 3) for f in frames)
    x0, y0, x1, y1 = inset_box(320)
    first, last = frames[0][y0:y1, x0:x1].astype(int), frames[-1][y0:y1, x0:x1].astype(int)
    assert np.abs(first - NO_VIEW).max() <= 8  # nothing seen yet (GIF palettes are near, not exact)
    assert np.abs(last - NO_VIEW).mean() > 30 and last.std() > 10  # the robot's latest view
    # the room view changes as the robot moves (outside the inset and the caption)
    assert np.abs(frames[0][100:220, 120:].astype(int) - frames[len(frames) // 2][100:220, 120:]).max() > 50
    assert said[:3] == ["navigate to kitchen-1", "look for milk on kitchen-1", "pick milk"]
    assert "place milk at slot 0 of dining" in said
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.slow
def test_simulate_days_video_dir_and_same_outcome_without(run, milk_home, tmp_path):
    videos = tmp_path / "videos"
    args = ["--home", milk_home, "simulate-days", "--sim", "--days", "1", "--stm-every", "2", "--seeds", "5"]
    with_video = run.json(*args, "--video", videos)
    without = run.json(*args)
    assert json.dumps(_strip(with_video), sort_keys=True) == json.dumps(_strip(without), sort_keys=True)
    day = with_video["days"][0]
    assert day["breakfast"] == "just-milk" and "video" not in without["days"][0]
    assert day["video"]["path"] == str((videos / "seed-5-day-01.gif").absolute())
    assert sorted(p.name for p in videos.iterdir()) == ["seed-5-day-01.gif"]
    assert len(_gif_frames(videos / "seed-5-day-01.gif")) == day["video"]["frames"]


BAD = [
    (["serve", "just-milk", "--sim", "--video", "/proc/run.gif"], "cannot write"),
    (["serve", "just-milk", "--sim", "--video", "{tmp}/run.avi"], "unknown video format '.avi'"),
    (["serve", "just-milk", "--sim", "--video", "{tmp}/run"], "unknown video format"),
    (["serve", "just-milk", "--sim", "--video", "{tmp}/no/such/dir/run.gif"], "does not exist"),
    (["serve", "just-milk", "--sim", "--video", "{tmp}"], "is a directory"),
    (["serve", "just-milk", "--video", "{tmp}/run.gif"], "--video needs --sim"),
    (["surprise", "--sim", "--video", "{tmp}/run.webm"], "unknown video format"),
    (["simulate-days", "--sim", "--days", "1", "--video", "{tmp}/a-file"], "exists and is not a directory"),
    (["simulate-days", "--sim", "--days", "1", "--video", "/proc/videos"], "cannot write"),
    (["simulate-days", "--sim", "--days", "1", "--video", "{tmp}/run.gif"], "give a directory"),
    (["simulate-days", "--days", "1", "--video", "{tmp}/videos"], "need --sim"),
    (["reproduce", "all", "--video", "--shard", "1/2", "--out", "{tmp}/s.json", "--robot", "ideal",
      "--household", "tidy"], "--video goes without --shard"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_bad_video_input_is_one_line_before_any_run(run, milk_home, tmp_path, monkeypatch, args, message):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a-file").write_text("not a directory")
    refused_before_any_run(run, milk_home, out, monkeypatch, args, message)


def test_mp4_without_the_extra_names_it(run, milk_home, tmp_path, monkeypatch):
    import breakfast_cli.sessions.episode as episode

    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import imageio_ffmpeg now raises ImportError
    monkeypatch.setattr(episode, "run_setup", lambda *a, **k: pytest.fail("the run started"))
    before = snapshot(milk_home)
    err = run("serve", "just-milk", "--sim", "--video", tmp_path / "run.mp4", code=2).stderr
    assert "pip install 'breakfast-cli[video]'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run.mp4").exists() and snapshot(milk_home) == before
    assert run.json("stm", "show")["window"] == []
