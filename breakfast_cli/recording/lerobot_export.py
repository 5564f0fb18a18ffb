"""A recording (--record run.mcap) as a LeRobot episode: `breakfast record export RUN.mcap --lerobot DIR`.

    stage_recording(Path("run.mcap"), Path("DIR/.lerobot-staging-x/rec-001"))   # -> {"frames": n}

The recording is replayed in time order into the same RowState the live export uses
(recording/lerobot_rows.py), and a row is taken every 1/FPS s from the moment the robot had a
belief, a camera frame and a joint reading: the encoders (/joint_states), the gripper's opening
(the two finger joints), the believed base (/tf map->odom after each correction times /odom; a
/base_pose the mind acted on), the commands (/cmd_vel, /arm_controller/command,
/gripper_controller/gripper_action/goal), the step (/narration).  The pictures are the robot's
OWN frames (/head_camera/...), held from one look to the next and shrunk to the dataset's QVGA:
a recording holds no others (the live export renders the head camera at FPS instead; each
episode's ``labels/image_source`` says which).  /truth/ topics are never read.

Only recordings that hold the commands can be exported (made since --record writes them);
an older one is refused with one line.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording import lerobot_format as fmt
from breakfast_cli.base.planar import compose
from breakfast_cli.recording.lerobot_rows import RowState

COMMAND_TOPICS = ("/cmd_vel", "/arm_controller/command", "/gripper_controller/gripper_action/goal")
READ = {"/odom", "/tf", "/base_pose", "/joint_states", "/narration", "/head_camera/rgb/image_raw/compressed",
        "/head_camera/depth_registered/image_raw", *COMMAND_TOPICS}


def check_exportable(path: Path) -> dict:
    """The recording's info (recording/reader.py) when it can become an episode; one line otherwise."""
    from breakfast_cli.recording.reader import recording_info

    info = recording_info(path)
    have = {t["topic"] for t in info["topics"] if t["messages"]}
    if not have & set(COMMAND_TOPICS):
        raise BreakfastError(f"{path}: it holds no commands ({', '.join(COMMAND_TOPICS)}): recorded before --record "
                             "wrote them; record the setup again to export it")
    if info["outcome"] is None:
        raise BreakfastError(f"{path}: it holds no outcome (an unfinished recording?): nothing to label the episode with")
    if "/head_camera/rgb/image_raw/compressed" not in have or "/joint_states" not in have:
        raise BreakfastError(f"{path}: it holds no camera frames or no joint states: nothing to export")
    return info


def _planar(pose) -> tuple[float, float, float]:
    q = pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    return (float(pose.position.x), float(pose.position.y), yaw)


def _messages(path: Path):
    """(log time s, topic, decoded message) for the topics read, in log-time order."""
    from mcap.reader import make_reader
    from mcap_protobuf.decoder import DecoderFactory

    factory, decoders = DecoderFactory(), {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=sorted(READ), log_time_order=True):
            dec = decoders.get(channel.id)
            if dec is None:
                dec = decoders[channel.id] = factory.decoder_for(channel.message_encoding, schema)
            yield message.log_time / 1e9, channel.topic, dec(message.data)


def _rgb(msg) -> np.ndarray:
    import cv2

    bgr = cv2.imdecode(np.frombuffer(msg.data, np.uint8), cv2.IMREAD_COLOR)
    return cv2.resize(bgr, (fmt.WIDTH, fmt.HEIGHT), interpolation=cv2.INTER_AREA)[..., ::-1]


def _depth(msg) -> np.ndarray:
    import cv2

    mm = np.frombuffer(msg.data, "<u2").reshape(msg.height, msg.width)
    return cv2.resize(mm, (fmt.WIDTH, fmt.HEIGHT), interpolation=cv2.INTER_NEAREST)  # no mixing across edges


def stage_recording(path: Path, where: Path) -> dict:
    from breakfast_cli.recording.lerobot_stage import StagedEpisode, episode_labels

    info = check_exportable(path)
    run = info["run"]
    rows = RowState([s for s in str(run.get("items", "")).split(",") if s])
    stage = StagedEpisode(where)
    try:
        enc = opening = rgb = depth = None
        has_odom = any(t["topic"] == "/odom" and t["messages"] for t in info["topics"])
        map_odom = None
        next_t = None

        def emit_until(t: float) -> None:
            nonlocal next_t
            if enc is None or rgb is None or depth is None or not rows.has_belief():
                return
            if next_t is None:
                next_t = t
            while next_t <= t + 1e-9:
                state, action = rows.row(enc, opening, rows.belief())
                stage.add(rgb, depth, state, action, rows.task)
                next_t += 1.0 / fmt.FPS

        for t, topic, msg in _messages(path):
            emit_until(t)
            if topic == "/odom":
                rows.on_odometry(_planar(msg.pose))
                if map_odom is not None:
                    rows.on_belief(compose(map_odom, rows.odom), rows.odom)
            elif topic == "/tf":
                for tf in msg.transforms:
                    pose = _planar(type("P", (), {"position": tf.translation, "orientation": tf.rotation}))
                    if (tf.parent_frame_id, tf.child_frame_id) == ("map", "odom") and has_odom:
                        map_odom = pose
                        if rows.odom is not None:
                            rows.on_belief(compose(map_odom, rows.odom), rows.odom)
                    elif (tf.parent_frame_id, tf.child_frame_id) == ("odom", "base_link") and not has_odom:
                        rows.on_belief(pose)  # a robot without odometry: the base it believed, at each look
            elif topic == "/base_pose":
                rows.on_belief(_planar(msg.pose), rows.odom)
            elif topic == "/joint_states":
                joints = {j.name: float(j.position) for j in msg.joints}
                enc = {j: joints[j] for j in fmt.JOINTS}
                opening = joints.get("l_finger", 0.0) + joints.get("r_finger", 0.0)
            elif topic == "/narration":
                rows.on_narration(msg.message)
            elif topic == "/cmd_vel":
                v = {j.name: float(j.velocity) for j in msg.joints}
                rows.on_command("base", {"linear": v["linear_x"], "angular": v["angular_z"]})
            elif topic == "/arm_controller/command":
                rows.on_command("joints", {j.name: float(j.position) for j in msg.joints})
            elif topic == "/gripper_controller/gripper_action/goal":
                g = msg.joints[0]
                rows.on_command("gripper", {"opening": None if math.isnan(g.position) else float(g.position),
                                            "effort": float(g.effort)})
            elif topic == "/head_camera/rgb/image_raw/compressed":
                rgb = _rgb(msg)
            elif topic == "/head_camera/depth_registered/image_raw":
                depth = _depth(msg)
        emit_until(info["end_s"])
        if stage.rows == 0:
            raise BreakfastError(f"{path}: no moment with a belief, a frame and a joint reading: nothing to export")
        stage.write(episode_labels(info["outcome"], {k: _number(v) for k, v in run.items()}, "robot's frames, held"))
    except BaseException:
        stage.abort()
        raise
    return {"path": str(path), "frames": stage.rows}


def _number(v):
    try:
        return int(v)
    except (TypeError, ValueError):
        return v
