"""One setup as a LeRobot episode, recorded on the world's side from the robot's own view.

    ep = EpisodeRecorder(Path("DIR/.lerobot-staging-x/setup-001"), breakfast=["milk", "cup"], seed=3)
    run_setup(items, ..., observers=[ep])    # sessions/episode.py: attach, on_* hooks, finish
    info = ep.close(outcome_json, labels)    # the staged episode complete: {"frames": n}
    ep.discard()                             # instead, after a failed or interrupted run

Every 1/FPS simulated seconds (the body's timer, under its own key) one row is sampled
(recording/lerobot_rows.py says what it holds):

- observation.state: the joint encoders (read as the Hardware's encoders read them, flaws and
  all), the gripper's opening, and the base pose the robot BELIEVES: the last belief its mind
  published (a laser correction, a look, a place) carried forward by the wheel odometry since.
  The ideal robot has a motion-capture sensor instead of odometry: its belief is that sensor.
- observation.images.head / head_depth: the head camera rendered from where the camera is (its
  extrinsic error included), in the camera's QVGA mode, with its sensor noise and one lighting
  for the episode, from a noise stream of its own: the robot's own frames are untouched.
- action: the last command the mind sent (Hardware.on_command).
- the task: "set the breakfast <items>: <the executor's current step>".

The rows start at the mind's first belief.  Nothing here goes back to the robot and no physics
is stepped; the scored truth arrives only in ``close(outcome)`` and goes to the episode's labels,
never into a row.  A failure while recording (a full disk) stops the recording, keeps the error,
and ``close`` raises it (the run itself goes on untouched).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording import lerobot_format as fmt
from breakfast_cli.recording.lerobot_rows import RowState

TIMER_KEY = "lerobot"
CHECKS_PER_ROW = 4  # the timer looks 4x per row, so a row falls within a quarter row of its time


class EpisodeRecorder:
    def __init__(self, stage: Path, breakfast, seed: int):
        fmt.require_lerobot()
        self.stage = Path(stage)
        self.seed = int(seed)
        self.rows = RowState(breakfast)
        self.error: Exception | None = None
        self._body = None
        self._staged = None
        self._next = 0.0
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
            self.rows.on_odometry(data["pose"])

    def on_publish(self, t: float, topic: str, data) -> None:
        if topic == "narration":
            self.rows.on_narration(data["text"])
        elif topic == "localisation":
            self.rows.on_belief(data["pose"], data["odom"])
        elif topic in ("camera", "belief_check"):
            self.rows.on_belief(data["base"], self.rows.odom)

    def on_command(self, t: float, kind: str, data) -> None:
        self.rows.on_command(kind, data)

    def finish(self) -> None:
        """The run is over: no more rows; the videos are closed."""
        self._stop()
        if self._staged is not None:
            self._guard(self._staged.close_videos)

    def close(self, outcome: dict, labels: dict | None = None) -> dict:
        """Write the staged episode's rows and labels (the scored outcome); {"frames": n}."""
        from breakfast_cli.recording.lerobot_stage import episode_labels

        if self._body is None:
            raise BreakfastError("--lerobot: the episode recorder was never attached to a run")
        self.finish()
        if self.error is None and self._staged.rows == 0:
            self.error = RuntimeError("the run ended before the robot's first belief: no row to write")
        self._guard(self._staged.write, episode_labels(outcome, labels or {}, "head camera at fps"))
        if self.error is not None:
            self.discard()
            raise BreakfastError(f"--lerobot: recording the episode failed ({type(self.error).__name__}: {self.error})")
        return {"frames": self._staged.rows}

    def discard(self) -> None:
        self._stop()
        if self._staged is not None:
            self._staged.abort()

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
        from breakfast_cli.recording.lerobot_stage import StagedEpisode

        self._staged = StagedEpisode(self.stage)
        self._next = self._body.sim_time
        self._body.every(1.0 / fmt.FPS / CHECKS_PER_ROW, self._tick, key=TIMER_KEY)

    def _tick(self, t: float) -> None:
        self._guard(self._sample, t)

    def _sample(self, t: float) -> None:
        if t + 1e-9 < self._next:
            return
        if self.rows.odom is None and self.rows.has_belief():  # the ideal robot: its motion capture
            self.rows.on_belief(self._body.true_base_pose())
        belief = self.rows.belief()
        if belief is None:  # before the mind's first belief: no row (the episode starts there)
            self._next = t + 1.0 / fmt.FPS
            return
        n = 0
        while self._next <= t + 1e-9:  # a merged physics step may cross several rows: each is sampled
            self._next += 1.0 / fmt.FPS
            n += 1
        self._row(belief, n)

    def _row(self, belief, repeat: int) -> None:
        from breakfast_cli.body.camera import CameraPose
        from breakfast_cli.world.camera import render_rgbd

        body = self._body
        enc = body.encoders(list(fmt.JOINTS))
        state, action = self.rows.row(enc, body.gripper_reading()[0], belief)
        pose = CameraPose.from_eye_forward_up(*body.true_camera_pose())
        frame = render_rgbd(self._client, pose, seed=int(self._rng.integers(2**31)), intrinsics=self._intrinsics,
                            lighting=self._light)
        self._staged.add(frame.rgb, frame.depth_mm(), state, action, self.rows.task, repeat)
