"""One setup as a LeRobot episode, recorded on the world's side from the robot's own view.

    ep = EpisodeRecorder(Path("DIR/.lerobot-staging-x/seed-0-day-01"), breakfast=["milk", "cup"], seed=3)
    run_setup(items, ..., observers=[ep])    # sessions/episode.py: attach, on_* hooks, finish
    info = ep.close(outcome_json, labels)    # the staged episode complete: {"frames": n}
    ep.discard()                             # instead, after a failed or interrupted run

Every 1/FPS simulated seconds (the body's timer, under its own key) one row is sampled:

- observation.state: the joint encoders (what the Hardware's encoders read, their flaws and
  all), the gripper's opening, and the base pose the robot BELIEVES: the last belief its mind
  published (a laser correction, a look, a place) carried forward by the wheel odometry since,
  as its localiser does.  The ideal robot has a motion-capture sensor instead of odometry: its
  belief is that sensor's reading.
- observation.images.head / head_depth: the head camera rendered from where the camera is
  (as the camera itself sees; its extrinsic error included), at the camera's QVGA mode, with
  its sensor noise and one lighting for the episode, from a noise stream of its own: the
  robot's own renders and their noise are untouched.
- action: the last command the mind sent (Hardware.on_command): joint targets (the encoder
  readings until a joint is first commanded), base twist, gripper goal (relaxed: effort 0).
- the task: "<breakfast>: <the executor's current step>", from its narration.

Nothing here goes back to the robot and no physics is stepped; the scored truth arrives only
in ``close(outcome)`` and goes to the episode's labels, never into a row.  A failure while
recording (a full disk) stops the recording, keeps the error and ``close`` raises it.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording import lerobot_format as fmt
from breakfast_cli.recording.lerobot_stats import ImageStats, vector_stats

TIMER_KEY = "lerobot"
SENSED_JOINTS = fmt.JOINTS


def _compose(a, b):
    """Planar poses (x, y, yaw): a then b in a's frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], _wrap(a[2] + b[2]))


def _between(a, b):
    """b seen from a: the motion from pose a to pose b."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, _wrap(b[2] - a[2]))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class EpisodeRecorder:
    def __init__(self, stage: Path, breakfast, seed: int):
        fmt.require_lerobot()
        self.stage = Path(stage)
        self.breakfast = ", ".join(breakfast)
        self.seed = int(seed)
        self.error: Exception | None = None
        self._body = None
        self._videos: list = []
        self._state: list[np.ndarray] = []
        self._action: list[np.ndarray] = []
        self._task_of_row: list[int] = []
        self._tasks: list[str] = []
        self._step = "start"
        self._where: dict[str, str] = {}  # item -> the table the robot last looked for it on
        self._odom = None  # the wheel odometry's latest reading
        self._anchor = None  # (believed pose, odometry then) of the mind's latest published belief
        self._targets: dict[str, float] = {}
        self._twist = (0.0, 0.0)
        self._gripper = (None, 0.0)
        self._next = None
        self._rows = 0
        self._done = False

    # -- the observer's hooks (sessions/episode.py) ------------------------------------------------
    def attach(self, world, body) -> None:
        from breakfast_cli.body.camera import CAMERA_MODES
        from breakfast_cli.world.camera import Lighting

        self._body, self._client = body, world.client
        self._intrinsics = CAMERA_MODES[fmt.CAMERA_MODE]
        self._rng = np.random.default_rng([self.seed, 0x1E40B07])  # the dataset camera's own noise stream
        self._light = Lighting.sample(self._rng)  # one room lighting for the episode
        self._guard(self._open)

    def on_sensor(self, t: float, topic: str, data) -> None:
        if topic == "odometry":
            self._odom = tuple(data["pose"])

    def on_publish(self, t: float, topic: str, data) -> None:
        if topic == "narration":
            self._step = self._task_step(str(data["text"]))
        elif topic == "localisation":
            self._anchor = (tuple(data["pose"]), tuple(data["odom"]))
        elif topic in ("camera", "belief_check"):
            self._anchor = (tuple(data["base"]), self._odom)

    def on_command(self, t: float, kind: str, data) -> None:
        if kind == "joints":
            self._targets.update({k: v for k, v in data.items() if k in SENSED_JOINTS})
        elif kind == "base":
            self._twist = (data["linear"], data["angular"])
        elif kind == "gripper":
            self._gripper = (data["opening"], data["effort"])

    def finish(self) -> None:
        """The run is over: no more rows; the videos are closed."""
        self._stop()
        if self.error is None:
            self._guard(self._close_videos)

    def close(self, outcome: dict, labels: dict | None = None) -> dict:
        """Write the staged episode's rows and labels (the scored outcome); {"frames": n}."""
        if self._body is None:
            raise BreakfastError(f"--lerobot: the episode recorder was never attached to a run")
        if not self._done:
            self.finish()
        if self.error is None and self._rows == 0:
            self.error = RuntimeError("the run ended before the robot's first belief: no frame to write")
        if self.error is None:
            self._guard(self._write, outcome, labels or {})
        if self.error is not None:
            self.discard()
            raise BreakfastError(f"--lerobot: recording the episode failed ({type(self.error).__name__}: {self.error})")
        return {"frames": self._rows}

    def discard(self) -> None:
        self._stop()
        for v in self._videos:
            v.abort()
        shutil.rmtree(self.stage, ignore_errors=True)

    # -- sampling --------------------------------------------------------------------------------
    def _guard(self, fn, *args) -> None:
        if self.error is not None:
            return
        try:
            fn(*args)
        except Exception as exc:  # noqa: BLE001 - a recorder's fault must not reach the robot
            self.error = exc
            self._stop()

    def _stop(self) -> None:
        if self._body is not None and not self._done:
            self._body.every(None, None, key=TIMER_KEY)
        self._done = True

    def _open(self) -> None:
        from breakfast_cli.recording.lerobot_video import EpisodeVideo

        self.stage.mkdir(parents=True, exist_ok=True)
        self._videos = [EpisodeVideo(self.stage / "head.mp4", depth=False),
                        EpisodeVideo(self.stage / "head_depth.mp4", depth=True)]
        self._rgb_stats, self._depth_stats = ImageStats(3, 256, 1 / 255), ImageStats(1, 65536, 1.0)
        self._next = self._body.sim_time
        self._body.every(1.0 / fmt.FPS / 4, self._tick, key=TIMER_KEY)  # checked 4x per row: rows fall on the grid

    def _tick(self, t: float) -> None:
        self._guard(self._sample, t)

    def _sample(self, t: float) -> None:
        if t + 1e-9 < self._next:
            return
        belief = self._belief()
        if belief is None:  # before the mind's first belief: no row (the episode starts there)
            self._next = t + 1.0 / fmt.FPS
            return
        n = 0
        while self._next <= t + 1e-9:  # a merged physics step may cross several rows: each is sampled
            self._next += 1.0 / fmt.FPS
            n += 1
        self._row(belief, n)

    def _belief(self):
        if self._odom is None:  # the ideal robot: its motion-capture sensor is its belief
            return tuple(self._body.true_base_pose()) if self._anchor is not None else None
        if self._anchor is None:
            return None
        pose, odom_then = self._anchor
        if odom_then is None:
            return pose
        return _compose(pose, _between(odom_then, self._odom))

    def _row(self, belief, repeat: int) -> None:
        from breakfast_cli.body.camera import CameraPose
        from breakfast_cli.world.camera import render_rgbd

        body = self._body
        enc = body.encoders(list(SENSED_JOINTS))
        width = body.gripper_reading()[0]
        state = np.array([enc[j] for j in SENSED_JOINTS] + [width, *belief], dtype=np.float32)
        targets = [self._targets.get(j, enc[j]) for j in SENSED_JOINTS]
        goal, effort = self._gripper
        action = np.array(targets + [*self._twist, width if goal is None else goal, effort], dtype=np.float32)
        pose = CameraPose.from_eye_forward_up(*body.true_camera_pose())
        frame = render_rgbd(self._client, pose, seed=int(self._rng.integers(2**31)), intrinsics=self._intrinsics,
                            lighting=self._light)
        depth = frame.depth_mm()
        task = f"set the breakfast {self.breakfast}: {self._step}"
        if task not in self._tasks:
            self._tasks.append(task)
        for _ in range(repeat):
            self._videos[0].add(frame.rgb)
            self._videos[1].add(depth)
            self._rgb_stats.add(frame.rgb)
            self._depth_stats.add(depth)
            self._state.append(state)
            self._action.append(action)
            self._task_of_row.append(self._tasks.index(task))
            self._rows += 1

    def _task_step(self, text: str) -> str:
        """The executor's narration as a step: "look for milk on kitchen-1" also tells where the
        milk is picked from ("pick milk from kitchen-1")."""
        if text.startswith("look for ") and " on " in text:
            item, table = text[len("look for "):].split(" on ", 1)
            self._where[item] = table
        if text.startswith("pick ") and text[5:] in self._where:
            return f"{text} from {self._where[text[5:]]}"
        return text

    def _close_videos(self) -> None:
        for v in self._videos:
            v.close()

    def _write(self, outcome: dict, labels: dict) -> None:
        np.savez(self.stage / "rows.npz", state=np.stack(self._state), action=np.stack(self._action),
                 task_of_row=np.asarray(self._task_of_row, dtype=np.int64))
        stats = {"observation.state": vector_stats(np.stack(self._state)),
                 "action": vector_stats(np.stack(self._action)),
                 fmt.HEAD: self._rgb_stats.stats(), fmt.HEAD_DEPTH: self._depth_stats.stats()}
        doc = {"length": self._rows, "tasks": self._tasks, "stats": stats, "labels": episode_labels(outcome, labels)}
        tmp = self.stage / "episode.json.tmp"
        tmp.write_text(json.dumps(doc, sort_keys=True), encoding="utf-8")
        tmp.replace(self.stage / "episode.json")  # the stage is complete only with this file


def episode_labels(outcome: dict, labels: dict) -> dict:
    """The episode's outcome labels (scored from the truth after the run; never an observation)."""
    objects = outcome.get("objects") or []
    return {
        "correct": bool(outcome.get("correct")),
        "items": [str(o.get("item")) for o in objects],
        "delivered": [bool(o.get("delivered")) for o in objects],
        "pe": [bool(o.get("pe")) for o in objects],
        "me": [bool(o.get("me")) for o in objects],
        "ge": [bool(o.get("ge")) for o in objects],
        "user_fetch": [bool(o.get("user_fetch")) for o in objects],
        "pose_error_m": [None if o.get("pose_error_m") is None else float(o["pose_error_m"]) for o in objects],
        "seed": int(labels.get("seed", 0)),
        "day": int(labels.get("day", 0)),
        "kind": str(labels.get("kind", "serve")),
        "robot": str((outcome.get("robot") or {}).get("kind", "")),
        "household": str((outcome.get("robot") or {}).get("household", "")),
        "world_seed": int(labels.get("world_seed", labels.get("seed", 0))),
    }
