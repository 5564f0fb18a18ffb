"""What the executor's jobs share: one object's attempt as the robot saw it, what a look
saw, the report it hands back, the two exceptions that steer a run, and its budget's clock.

    a = ObjectReport("milk")          # filled in by looking, picking, placing and recovery
    RobotReport(objects, checks, log, sim_seconds, wall_seconds)
    raise Retry("empty pick", why, table)   # something the robot noticed and can retry after
    raise OutOfBudget(why)
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

UNKNOWN_LOOKALIKE = "unknown look-alike"  # what it holds (or saw) is none of its catalog's objects
OBJECT_SIM_BUDGET = 150.0  # simulated seconds per object attempt
OBJECT_CPU_BUDGET = 60.0  # CPU seconds (mind and hardware) per object attempt (a guard against a hang)


def budget_clock(port) -> float:
    """The clock of the hang guard: CPU time of this thread and of the hardware serving it.  A
    wall clock would let a busy machine (or a worker sharing its process) spend an object's
    budget and change the outcome of a seed; one attempt costs a few CPU seconds however
    loaded the machine is."""
    return time.thread_time() + port.compute_seconds()


@dataclass
class PickTry:
    """One grasp attempt as the robot saw it: which frame's detection it used, what it stamped."""

    frame: int | None = None
    perceived: tuple | None = None
    closed_tag: str | None = None
    release_tag: str | None = None
    dropped: bool = False  # the robot felt the hand empty before it could release


@dataclass
class ObjectReport:
    item: str
    graspable: bool = True
    slot: int | None = None
    source_table: str | None = None
    failed: str = ""
    user_fetch: bool = False
    attempts: int = 0
    tries: list[PickTry] = field(default_factory=list)
    recoveries: list[str] = field(default_factory=list)  # what the robot noticed and retried
    views: int = 0  # camera looks it took for this object (scans, close looks, checks)
    grasp_axis: str | None = None  # the grasp it closed: "lateral" | "forward" | "diagonal"
    grasp_approach: str | None = None  # how the hand came in ("top": straight down)
    # the robot's own account: whether it believes the object stands at its slot (its own
    # camera's check of the set-down, or the user asked to bring it), and what it believes it
    # took instead (a catalog name, UNKNOWN_LOOKALIKE, or None)
    believed_delivered: bool = False
    believed_mistaken_for: str | None = None
    noticed: list[str] = field(default_factory=list)  # what it saw along the way (a neighbour moved)

    # working beliefs (not reported)
    perceived: tuple | None = None
    perceived_yaw: float | None = None
    frame: int | None = None
    grasp: object = None


@dataclass
class LookView:
    """The last view a look took: its frame, everything detected in it, and the detection of
    the wanted object the look chose (None when it was not seen)."""

    table: str
    frame: object
    detections: list
    chosen: object = None


@dataclass
class RobotReport:
    objects: list[ObjectReport]
    checks: list[dict]  # {"tag", "kind": "look" | "place", "base": (x, y, yaw), "eye": (x, y, z) | None}
    log: list[str]
    sim_seconds: float
    wall_seconds: float


class OutOfBudget(Exception):
    pass


class Retry(Exception):
    """The robot noticed something it can recover from (empty pick, drop, bad set-down)."""

    def __init__(self, kind: str, why: str, table: str | None = None):
        super().__init__(why)
        self.kind = kind
        self.table = table


def bound_radius(obj) -> float:
    """The radius of an upright cylinder round a catalog object, whatever its yaw."""
    return math.hypot(obj.size[0], obj.size[1]) / 2 if obj.shape == "box" else min(obj.size[:2]) / 2
