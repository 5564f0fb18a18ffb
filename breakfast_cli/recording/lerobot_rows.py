"""What one dataset row says, from what the robot sensed, believed, was doing and was told to do.

    rows = RowState(breakfast=["milk", "cup"])
    rows.on_odometry(pose)                    # the wheel odometry's reading
    rows.on_belief(pose, odom=None)           # a pose the mind published (odom: the odometry then)
    rows.on_narration("pick milk")            # the executor's current step
    rows.on_command(kind, data)               # "joints" {name: target}, "base" {linear, angular},
                                              # "gripper" {opening (None: relaxed), effort}
    rows.belief()                             # the believed base pose now, or None before the first
    state, action, task = rows.row(encoders, opening, belief)

Shared by the live recorder (world/lerobot_recorder.py, fed by the Hardware's observer hooks) and
the export of a recording (recording/lerobot_export.py, fed by its messages), so both say the
same thing the same way.  The believed pose between two beliefs the mind published is the last
one carried forward by the wheel odometry since, as the robot's localiser itself does it.
"""

from __future__ import annotations

import numpy as np

from breakfast_cli.base.planar import between, compose
from breakfast_cli.recording import lerobot_format as fmt


class RowState:
    def __init__(self, breakfast):
        self.breakfast = ", ".join(breakfast)
        self.odom = None  # the wheel odometry's latest reading
        self._anchor = None  # (believed pose, odometry then)
        self._step = "start"
        self._where: dict[str, str] = {}  # item -> the table the robot last looked for it on
        self._targets: dict[str, float] = {}
        self._twist = (0.0, 0.0)
        self._gripper = (None, 0.0)

    def on_odometry(self, pose) -> None:
        self.odom = tuple(float(v) for v in pose)

    def on_belief(self, pose, odom=None) -> None:
        self._anchor = (tuple(float(v) for v in pose), None if odom is None else tuple(float(v) for v in odom))

    def on_narration(self, text: str) -> None:
        """The step as a task: "look for milk on kitchen-1" also tells where the milk is picked
        from ("pick milk from kitchen-1")."""
        text = str(text)
        if text.startswith("look for ") and " on " in text:
            item, table = text[len("look for "):].split(" on ", 1)
            self._where[item] = table
        if text.startswith("pick ") and text[5:] in self._where:
            text = f"{text} from {self._where[text[5:]]}"
        self._step = text

    def on_command(self, kind: str, data) -> None:
        if kind == "joints":
            self._targets.update({k: float(v) for k, v in data.items() if k in fmt.JOINTS})
        elif kind == "base":
            self._twist = (float(data["linear"]), float(data["angular"]))
        elif kind == "gripper":
            self._gripper = (None if data["opening"] is None else float(data["opening"]), float(data["effort"]))

    def has_belief(self) -> bool:
        return self._anchor is not None

    def belief(self):
        """The believed base pose now: the last published belief moved on by the odometry since."""
        if self._anchor is None:
            return None
        pose, odom_then = self._anchor
        if odom_then is None or self.odom is None:
            return pose
        return compose(pose, between(odom_then, self.odom))

    @property
    def task(self) -> str:
        return f"set the breakfast {self.breakfast}: {self._step}"

    def row(self, encoders: dict, opening: float, belief) -> tuple[np.ndarray, np.ndarray]:
        """(observation.state, action) for this moment, in fmt.STATE_NAMES / ACTION_NAMES order;
        a joint never commanded yet is held where its encoder reads."""
        state = np.array([encoders[j] for j in fmt.JOINTS] + [opening, *belief], dtype=np.float32)
        goal, effort = self._gripper
        action = np.array([self._targets.get(j, encoders[j]) for j in fmt.JOINTS]
                          + [*self._twist, opening if goal is None else goal, effort], dtype=np.float32)
        return state, action
