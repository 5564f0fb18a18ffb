"""Recordings of runs (--record run.mcap), read back with the mcap package, not with our writer.

One short setup (the milk alone, about 40 simulated s) is served with and without a recording;
the file is read with mcap's reader and its protobuf decoder (the schemas the file carries).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from collections import defaultdict

import numpy as np
import pytest

from tests_support import require_extra

from conftest import INTERRUPTIBLE, refused_before_any_run, snapshot

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
require_extra("foxglove", "record")
require_extra("mcap_protobuf", "record")

SCHEMAS = {
    "/head_camera/rgb/image_raw/compressed": "foxglove.CompressedImage",
    "/head_camera/depth_registered/image_raw": "foxglove.RawImage",
    "/head_camera/rgb/camera_info": "foxglove.CameraCalibration",
    "/head_camera/rgb/detections": "foxglove.ImageAnnotations",
    "/head_camera/pose": "foxglove.PoseInFrame",
    "/base_scan": "foxglove.LaserScan",
    "/odom": "foxglove.Odometry",
    "/joint_states": "foxglove.JointStates",
    "/tf": "foxglove.FrameTransforms",
    "/amcl_pose": "foxglove.PoseInFrame",
    "/particlecloud": "foxglove.PosesInFrame",
    "/base_pose": "foxglove.PoseInFrame",
    "/objects/estimated": "foxglove.SceneUpdate",
    "/map": "foxglove.SceneUpdate",
    "/obstacle_map": "foxglove.PointCloud",
    "/narration": "foxglove.Log",
    "/truth/tf": "foxglove.FrameTransforms",
    "/truth/base_pose": "foxglove.PoseInFrame",
    "/truth/head_camera/pose": "foxglove.PoseInFrame",
    "/truth/objects": "foxglove.SceneUpdate",
}


@pytest.fixture
def milk_home(run, home):
    run("teach", "just-milk", "--items", "milk")
    return home


def _strip(doc):
    """The outcome without what may differ: timings (wall, CPU) and the recording's own facts."""
    if isinstance(doc, dict):
        return {k: _strip(v) for k, v in doc.items()
                if k not in ("wall_seconds", "record") and not k.endswith("cpu_seconds")}
    if isinstance(doc, list):
        return [_strip(v) for v in doc]
    return doc


def _read(path):
    """{topic: [(log_time ns, schema name, decoded message)]} in the file's order, and its metadata."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    out = defaultdict(list)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=False):
            out[channel.topic].append((message.log_time, schema.name, decoded))
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return out, metadata


def _xy(pose_msg):
    return pose_msg.pose.position.x, pose_msg.pose.position.y


@pytest.fixture
def counted(monkeypatch):
    """The frames and scans the robot took, counted at its port (the Hardware is in the world's
    driver process; each port call is one Hardware call there)."""
    from breakfast_cli.port.fetch import FetchPort as Hardware

    n = {"frames": 0, "scans": 0}
    frame, scan = Hardware.camera_frame, Hardware.laser_scan

    def camera_frame(self, *a, **k):
        n["frames"] += 1
        return frame(self, *a, **k)

    def laser_scan(self, *a, **k):
        n["scans"] += 1
        return scan(self, *a, **k)

    monkeypatch.setattr(Hardware, "camera_frame", camera_frame)
    monkeypatch.setattr(Hardware, "laser_scan", laser_scan)
    return n


@pytest.mark.slow
def test_serve_record_holds_what_the_robot_sensed_and_believed_beside_the_truth(run, milk_home, tmp_path, counted):
    path = tmp_path / "run.mcap"
    served = run.json("serve", "just-milk", "--sim", "--seed", "3", "--record", path)
    frames, scans = counted["frames"], counted["scans"]
    served_without = run.json("serve", "just-milk", "--sim", "--seed", "3")  # the next day, the same setup
    outcome = lambda d: {k: v for k, v in d.items() if k not in ("breakfast", "items", "reason", "day", "plan")}  # noqa: E731
    doc, without = {"outcome": outcome(served)}, {"outcome": outcome(served_without)}
    # an observer changes nothing: the same outcome apart from the "record" key (and wall times)
    assert "record" not in without["outcome"] and "objects" in without["outcome"]
    assert json.dumps(_strip(doc), sort_keys=True) == json.dumps(_strip(without), sort_keys=True)
    rec = doc["outcome"]["record"]
    assert rec["path"] == str(path) and rec["format"] == "mcap" and rec["bytes"] == path.stat().st_size > 0
    assert not list(tmp_path.glob(".*partial*"))

    topics, metadata = _read(path)
    assert {t: msgs[0][1] for t, msgs in topics.items() if t in SCHEMAS} == SCHEMAS
    assert sum(len(m) for m in topics.values()) == rec["messages"]
    # every frame and every scan the robot took, once each; a calibration and a belief per frame
    assert frames >= 3 and scans > 10  # a look, a closer look, a check of the set-down
    for t in ("/head_camera/rgb/image_raw/compressed", "/head_camera/depth_registered/image_raw",
              "/head_camera/rgb/camera_info", "/head_camera/rgb/detections", "/head_camera/pose",
              "/truth/head_camera/pose"):
        assert len(topics[t]) == frames, t
    # the encoders at 20 Hz besides, and what the mind commanded (for `record export --lerobot`)
    assert len(topics["/joint_states"]) > frames
    assert topics["/cmd_vel"] and topics["/arm_controller/command"] and topics["/gripper_controller/gripper_action/goal"]
    assert len(topics["/base_scan"]) == scans
    assert len(topics["/amcl_pose"]) == len(topics["/particlecloud"]) == scans  # a correction per scan
    # time stamps: simulated time, monotonic per topic, over the run's simulated seconds
    for t, msgs in topics.items():
        stamps = [m[0] for m in msgs]
        assert stamps == sorted(stamps), t
    end = max(m[0] for msgs in topics.values() for m in msgs) / 1e9
    assert abs(end - doc["outcome"]["sim_seconds"]) < 1.0

    # the images are what the camera's calibration says, and decode
    import cv2

    _, _, info = topics["/head_camera/rgb/camera_info"][0]
    _, _, jpeg = topics["/head_camera/rgb/image_raw/compressed"][0]
    rgb = cv2.imdecode(np.frombuffer(jpeg.data, np.uint8), cv2.IMREAD_COLOR)
    assert jpeg.format == "jpeg" and rgb.shape[:2] == (info.height, info.width)
    assert info.K[0] > 0 and jpeg.frame_id == info.frame_id
    _, _, depth = topics["/head_camera/depth_registered/image_raw"][-1]
    mm = np.frombuffer(depth.data, "<u2").reshape(depth.height, depth.width)
    assert depth.encoding == "16UC1" and 350 <= np.median(mm[mm > 0]) <= 4000  # the sensor's range, in mm
    # detections: boxes with class names, the milk among them
    labels = [tx.text.split()[0] for _, _, a in topics["/head_camera/rgb/detections"] for tx in a.texts]
    assert "milk" in labels
    assert all(len(p.points) == 4 for _, _, a in topics["/head_camera/rgb/detections"] for p in a.points)
    # the estimated milk and the true one, as scene entities
    assert any(e.id == "milk" for _, _, u in topics["/objects/estimated"] for e in u.entities)
    assert any(e.id == "milk" for _, _, u in topics["/truth/objects"] for e in u.entities)
    # the believed frames and the true ones
    believed = {tf.child_frame_id: tf.parent_frame_id for _, _, m in topics["/tf"] for tf in m.transforms}
    assert believed == {"odom": "map", "base_link": "odom", "head_camera_rgb_optical_frame": "base_link"}
    truth = {tf.child_frame_id for _, _, m in topics["/truth/tf"] for tf in m.transforms}
    assert truth == {"truth/base_link", "truth/head_camera_rgb_optical_frame"}
    assert "pick milk" in [log.message for _, _, log in topics["/narration"]]
    # the obstacle map after each look: 1 cm voxel centres (x, y, z float32) in the map frame,
    # each over a table top of the robot's map (a cube of /map), never the floor
    clouds = topics["/obstacle_map"]
    assert 1 <= len(clouds) <= frames
    _, _, cloud = clouds[-1]
    assert cloud.frame_id == "map" and cloud.point_stride == 12 and [f.name for f in cloud.fields] == list("xyz")
    pts = np.frombuffer(cloud.data, "<f4").reshape(-1, 3)
    tops = [(c.pose.position.x, c.pose.position.y, c.size.x / 2, c.size.y / 2, c.pose.position.z + c.size.z / 2)
            for _, _, u in topics["/map"] for e in u.entities for c in e.cubes]
    for x, y, z in pts:
        assert any(abs(x - cx) <= hx + 0.05 and abs(y - cy) <= hy + 0.05 and z > top for cx, cy, hx, hy, top in tops)

    # the belief it acted on (looks, places) against the truth at the same moments: what the JSON scores
    true_at = {t: _xy(m) for t, _, m in topics["/truth/base_pose"]}
    errors = [math.dist(_xy(m), true_at[t]) for t, _, m in topics["/base_pose"]]
    loc = doc["outcome"]["robot"]["localisation_error_m"]
    assert len(errors) >= 2
    assert np.mean(errors) == pytest.approx(loc["mean"], abs=1e-4)
    assert max(errors) == pytest.approx(loc["max"], abs=1e-4)
    assert max(errors) > 0  # the realistic robot's belief is not the truth

    # the outcome (without its own record key) in the file's metadata; record info reads it back
    assert json.loads(metadata["outcome"]["json"]) == {k: v for k, v in doc["outcome"].items() if k != "record"}
    info_doc = run.json("record", "info", path)
    assert {t["topic"]: t["messages"] for t in info_doc["topics"]} == {t: len(m) for t, m in topics.items()}
    assert info_doc["outcome"]["correct"] == doc["outcome"]["correct"] and info_doc["messages"] == rec["messages"]
    assert info_doc["duration_s"] == pytest.approx(end - min(m[0] for ms in topics.values() for m in ms) / 1e9, abs=1e-3)
    text = run("record", "info", path).stdout
    assert "/base_scan" in text and "foxglove.LaserScan" in text and "breakfast" in text


@pytest.mark.slow
def test_simulate_days_records_one_file_per_seed_and_day(run, milk_home, tmp_path):
    recs = tmp_path / "recs"
    args = ["--home", milk_home, "simulate-days", "--sim", "--days", "1", "--stm-every", "2", "--seeds", "5",
            "--robot", "ideal"]
    doc = run.json(*args, "--record", recs)
    day = doc["days"][0]
    assert day["record"]["path"] == str((recs / "seed-5-day-01.mcap").absolute())
    assert sorted(p.name for p in recs.iterdir()) == ["seed-5-day-01.mcap"]
    info = run.json("record", "info", recs / "seed-5-day-01.mcap")
    assert info["run"]["seed"] == "5" and info["run"]["day"] == "1" and info["run"]["robot"] == "ideal"
    counts = {t["topic"]: t["messages"] for t in info["topics"]}
    # the ideal robot has no laser or odometry: its believed base is its motion-capture pose
    assert "/base_scan" not in counts and counts["/head_camera/rgb/image_raw/compressed"] > 0
    assert info["outcome"]["robot"]["kind"] == "ideal"


def test_reproduce_all_record_marks_the_report_setup_of_each_run(tmp_path):
    """reproduce all --record: the setup whose final table the report shows first is recorded, it alone
    (the report links OUT[/ROBOT-HOUSEHOLD]/recordings/seed-S-day-01.mcap)."""
    from breakfast_cli.command_line.commands.reproduce_cmds import _config, _recordings
    from breakfast_cli.experiments.robot_runs import build_plan
    from breakfast_cli.sessions.app_state import AppState

    state = AppState(tmp_path / "home").detached()
    config = _config("all", state, [3, 4], 2, teach=True, surprise_seeds=[3], report_pictures=True)
    target = tmp_path / "out" / "recordings" / "seed-3-day-01.mcap"
    plan = build_plan(config, state, report_record=target)
    assert [(t.kind, t.seed, t.index, t.record) for t in plan.tasks if t.record] == [("setup", 3, 1, str(target))]
    target.parent.mkdir(parents=True)
    target.write_bytes(b"")
    assert "[seed-3-day-01.mcap](recordings/seed-3-day-01.mcap)" in _recordings(tmp_path / "out", tmp_path / "out")


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_run_leaves_no_file_under_the_final_name(milk_home, tmp_path, sig, code):
    """Ctrl-C or SIGTERM mid-run: no file under the final name, no partial file (SIGTERM left
    .run.partial-PID.mcap behind, issue 35)."""
    path = tmp_path / "run.mcap"
    proc = subprocess.Popen([sys.executable, "-m", "breakfast_cli", "--home", str(milk_home), "serve", "just-milk",
                             "--sim", "--record", str(path)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            env=dict(os.environ, BREAKFAST_HOME=str(milk_home)), **INTERRUPTIBLE)
    try:
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob(".run.partial-*")) and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        assert proc.poll() is None, proc.stderr.read().decode()
        time.sleep(1.0)  # mid-run
        proc.send_signal(sig)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == code, proc.stderr.read().decode()
    assert not path.exists() and not list(tmp_path.glob(".*partial*"))
    assert "Traceback" not in proc.stderr.read().decode()


@pytest.mark.slow
def test_a_failing_recorder_leaves_the_run_alone_and_says_so_after(tmp_path, monkeypatch):
    """A full disk mid-run: the robot finishes its setup untouched; then the recording's error, and no file."""
    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.recording import messages
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import run_setup

    def full_disk(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(messages, "compressed_image", full_disk)
    # the recorder runs beside the world, in its driver process: the disk fills up there too
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(
        "import breakfast_cli.recording.messages as m\n"
        "def full_disk(*a, **k):\n    raise OSError(28, 'No space left on device')\n"
        "m.compressed_image = full_disk\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(hook), os.environ.get("PYTHONPATH", "")]))
    finished = []

    def run(observers):
        result = run_setup(["milk"], seed=2, robot="ideal", observers=observers)
        finished.append(result.to_json())
        return result

    with pytest.raises(BreakfastError, match="recording failed .*No space left on device"):
        setup_outcome(run, tmp_path / "run.mcap")
    assert finished and finished[0]["objects"][0]["item"] == "milk"
    plain = run_setup(["milk"], seed=2, robot="ideal").to_json()
    assert json.dumps(_strip(finished[0]), sort_keys=True) == json.dumps(_strip(plain), sort_keys=True)
    assert [p.name for p in tmp_path.iterdir()] == ["hook"]


BAD = [
    (["serve", "just-milk", "--sim", "--record", "/proc/run.mcap"], "cannot write"),
    (["serve", "just-milk", "--sim", "--record", "{tmp}/run.bag"], "unknown recording format '.bag'"),
    (["serve", "just-milk", "--sim", "--record", "{tmp}/run"], "unknown recording format"),
    (["serve", "just-milk", "--sim", "--record", "{tmp}/no/such/dir/run.mcap"], "does not exist"),
    (["serve", "just-milk", "--sim", "--record", "{tmp}"], "is a directory"),
    (["serve", "just-milk", "--record", "{tmp}/run.mcap"], "--record needs --sim"),
    (["surprise", "--sim", "--record", "{tmp}/run.db3"], "unknown recording format"),
    (["simulate-days", "--sim", "--days", "1", "--record", "{tmp}/a-file"], "exists and is not a directory"),
    (["simulate-days", "--sim", "--days", "1", "--record", "{tmp}/run.mcap"], "give a directory"),
    (["simulate-days", "--days", "1", "--record", "{tmp}/recs"], "need --sim"),
    (["reproduce", "all", "--record", "--shard", "1/2", "--out", "{tmp}/s.json", "--robot", "ideal",
      "--household", "tidy"], "--record goes without --shard"),
    (["record", "info", "{tmp}/a-file"], "not a readable MCAP file"),
    (["record", "info", "{tmp}/a-fifo"], "not a regular file"),
    (["record", "info", "{tmp}/missing.mcap"], "no such recording"),
    (["record", "info", "{tmp}"], "is a directory"),
    (["record", "layout", "--out", "{tmp}"], "is a directory"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_bad_record_input_is_one_line_before_any_run(run, milk_home, tmp_path, monkeypatch, args, message):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a-file").write_text("not a directory, not a recording")
    os.mkfifo(out / "a-fifo")  # opened, it would block
    refused_before_any_run(run, milk_home, out, monkeypatch, args, message)


def test_record_without_the_extra_names_it(run, milk_home, tmp_path, monkeypatch):
    import breakfast_cli.sessions.episode as episode

    monkeypatch.setitem(sys.modules, "foxglove", None)  # import foxglove now raises ImportError
    monkeypatch.setattr(episode, "run_setup", lambda *a, **k: pytest.fail("the run started"))
    before = snapshot(milk_home)
    err = run("serve", "just-milk", "--sim", "--record", tmp_path / "run.mcap", code=2).stderr
    assert "pip install 'breakfast-cli[record]'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "run.mcap").exists() and snapshot(milk_home) == before


def test_layout_shows_the_recorded_topics(run, tmp_path):
    out = tmp_path / "layout.json"
    run("record", "layout", "--out", out)
    doc = json.loads(out.read_text())
    assert doc["version"] == 1
    found = set()

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("imageTopic", "calibrationTopic", "topicToRender", "value") and isinstance(v, str):
                    found.add(v.split(".")[0])
                if k in ("topics", "annotations") and isinstance(v, dict):
                    found.update(v)
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(doc["content"])
    assert {"/head_camera/rgb/image_raw/compressed", "/head_camera/rgb/detections", "/base_scan", "/particlecloud",
            "/base_pose", "/truth/base_pose", "/objects/estimated", "/truth/objects", "/narration"} <= found
    assert found <= set(SCHEMAS)  # nothing the recorder does not write
    assert not list(tmp_path.glob(".layout.json.*"))


def test_rotations_go_out_as_the_quaternions_they_are():
    from breakfast_cli.recording.messages import planar, quaternion
    from breakfast_cli.recording.recorder import _rotation

    rng = np.random.default_rng(0)
    for _ in range(200):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        R = _rotation(q)
        back = np.array(quaternion(R))
        assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-9  # q and -q are one rotation
    x, y, z, w = quaternion(planar((1.0, 2.0, 0.7))[:3, :3])
    assert (x, y) == (0.0, 0.0) and math.atan2(2 * w * z, 1 - 2 * z * z) == pytest.approx(0.7)
