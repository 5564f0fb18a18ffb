"""What a scored setup comes to: plain data the world's scorer hands back to whoever ran it.

    result.correct, result.objects (ObjectOutcome each), result.sim_seconds, result.robot, ...
    result.to_json()   # the setup's outcome JSON (breakfast_cli.world.scoring documents it)

The world scores (breakfast_cli.world.scoring) in its own process and these dataclasses cross
back to the caller, which may be the robot's mind's process: they live here, below both, so
that holding an outcome imports nothing of the world.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

# an outcome's "contacts" block (breakfast_cli.world.contacts counts them in the world's process)
CONTACT_KEYS = ("distractors", "other_objects", "knocked_over", "moved", "obstacles_touched")


def sum_contacts(docs) -> dict:
    """The sum of contacts documents (setups without one count nothing): plain JSON arithmetic,
    so a report summed in the mind's process imports nothing of the world."""
    out = dict.fromkeys(CONTACT_KEYS, 0)
    for d in docs:
        for k in CONTACT_KEYS:
            out[k] += int((d or {}).get(k, 0))
    return out


@dataclass
class ObjectOutcome:
    item: str
    delivered: bool
    pe: bool = False
    me: bool = False
    ge: bool = False
    user_fetch: bool = False
    pose_error_m: float | None = None
    reason: str = ""  # what the robot itself noticed (empty when all went well)
    attempts: int = 0
    perceived_error_m: float | None = None
    recoveries: list[str] = field(default_factory=list)
    views: int = 0  # camera looks the robot took for it
    grasp: dict | None = None  # {"axis", "approach"} of the last grasp it closed, or None
    mistaken_for: str | None = None  # a look-alike whose place a pick used instead of its own
    believed_delivered: bool = False  # the robot's own belief (its set-down check, or the user asked)
    believed_mistaken_for: str | None = None  # what the robot believes it took instead, or None
    noticed: list[str] = field(default_factory=list)  # what the robot saw along the way
    silent: bool = False  # not delivered, yet believed delivered

    def to_json(self) -> dict:
        d = asdict(self)
        d["note"] = d.pop("reason")  # the robot's own account of a failure: users want the why
        for k in ("pose_error_m", "perceived_error_m"):
            if d[k] is not None:
                d[k] = round(float(d[k]), 4)
        return d


@dataclass
class SetupResult:
    correct: bool
    objects: list[ObjectOutcome]
    sim_seconds: float
    wall_seconds: float
    log: list[str] = field(default_factory=list)
    robot: dict = field(default_factory=dict)
    video: dict | None = None  # {path, format, frames, bytes} when the run was filmed (world/recorder.py)
    contacts: dict | None = None  # what it touched that it must not (world/contacts.py)
    # CPU seconds the setup took: its own thread (world building, the mind) and the hardware
    # server thread (physics, rendering, laser), not the process's other threads (a worker's)
    cpu_seconds: float | None = None
    hardware_cpu_seconds: float = 0.0  # the server thread's part of it
    # with the world in a driver process of its own (sessions/world_process.py): the CPU
    # seconds of each side, and how many round trips the port made between them
    world_cpu_seconds: float | None = None
    mind_cpu_seconds: float | None = None
    round_trips: int | None = None
    port_cpu_seconds: float | None = None  # both sides' CPU seconds moving the port's batches
    record: dict | None = None  # {path, format, bytes, messages, topics}: the world side's recording
    record_error: str | None = None  # why the recording failed (the run itself went on untouched)

    def to_json(self) -> dict:
        doc = {"correct": self.correct, "objects": [o.to_json() for o in self.objects],
               "sim_seconds": round(self.sim_seconds, 2), "wall_seconds": round(self.wall_seconds, 2),
               "robot": self.robot,
               "timing": {"wall_seconds": round(self.wall_seconds, 2),
                          "cpu_seconds": None if self.cpu_seconds is None else round(self.cpu_seconds, 2)}}
        if self.world_cpu_seconds is not None:
            doc["timing"].update({"world_cpu_seconds": round(self.world_cpu_seconds, 2),
                                  "mind_cpu_seconds": round(self.mind_cpu_seconds or 0.0, 2),
                                  "round_trips": self.round_trips,
                                  "port_cpu_seconds": round(self.port_cpu_seconds or 0.0, 3)})
        if self.contacts is not None:
            doc["contacts"] = dict(self.contacts)
        if self.video is not None:
            doc["video"] = dict(self.video)
        if self.record is not None:
            doc["record"] = dict(self.record)
        return doc
