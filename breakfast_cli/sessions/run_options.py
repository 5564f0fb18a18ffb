"""How a simulated run sets up its robot: one frozen value, checked once, handed down whole.

    opts = RunOptions(robot="realistic", recovery=True, robot_seed=0, camera_correction=None)
    opts.correction          # the camera correction the mind applies (None for the ideal robot)
    opts.to_json()           # {"robot", "recovery", "robot_seed", "camera_correction"}: the
                             #   shard's setup_options and a recording's labels (the edge)
    RunOptions.from_json(d)  # the same back, with the defaults for what is missing

The robot kind is decided here: an unknown kind or a bad robot seed is a one-line
BreakfastError when the value is made, and the ideal robot (perfect self-knowledge) carries no
camera correction, whatever it was given.
"""

from __future__ import annotations

from dataclasses import dataclass

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_SEED

ROBOTS = ("realistic", "ideal")  # --robot: the simulated robot's kinds
KEYS = ("robot", "recovery", "robot_seed", "camera_correction")


@dataclass(frozen=True)
class RunOptions:
    robot: str = "realistic"
    recovery: bool = True
    robot_seed: int = 0
    camera_correction: dict | None = None  # robot/camera_correction.py's form, as calibrate stores it

    def __post_init__(self):
        if self.robot not in ROBOTS:
            raise BreakfastError(f"unknown robot '{self.robot}' (choices: {', '.join(ROBOTS)})")
        seed = self.robot_seed
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
            raise BreakfastError(f"--robot-seed must be an integer from 0 to {MAX_SEED} (got {seed})")
        object.__setattr__(self, "recovery", bool(self.recovery))
        if self.robot != "realistic":
            object.__setattr__(self, "camera_correction", None)

    @property
    def correction(self) -> dict | None:
        return self.camera_correction

    @property
    def calibrated(self) -> bool:
        return self.camera_correction is not None

    def to_json(self) -> dict:
        return {"robot": self.robot, "recovery": self.recovery, "robot_seed": self.robot_seed,
                "camera_correction": self.camera_correction}

    @classmethod
    def from_json(cls, doc: dict | None) -> RunOptions:
        doc = dict(doc or {})
        unknown = sorted(set(doc) - set(KEYS))
        if unknown:
            raise BreakfastError(f"unknown run option '{unknown[0]}' (options: {', '.join(KEYS)})")
        return cls(**doc)
