"""Ground truth logged at the robot's moments, for scoring after the fact.

The hardware writes a snapshot whenever the robot takes a camera frame ("frame:<n>") and
whenever the robot stamps a moment (`hardware.stamp(tag)`: a grasp closing, a release, a
place).  Nothing flows back: the robot gets no return value and never sees this log.

    log = TruthLog(world, body)
    log.snapshot("frame:3")
    log.after_step()       # each hardware step: which bodies the robot's links touch (contacts.py)
    log.contacts.summary(items) -> {"distractors", "other_objects", "knocked_over", "moved"}
    log["frame:3"] -> {"objects": {name: ((x, y, z), quat)}, "base": (x, y, yaw),
                       "camera_eye": (x, y, z), "pads": {name: (left touches, right touches)},
                       "distractors": {name: (x, y, z)}}   # what is no catalog object
"""

from __future__ import annotations


class TruthLog:
    def __init__(self, world, body):
        from breakfast_cli.world.contacts import ContactWatch

        self.world = world
        self.body = body
        self.entries: dict[str, dict] = {}
        self.contacts = ContactWatch(world, body)

    def after_step(self) -> None:
        self.contacts.after_step()

    def snapshot(self, tag: str) -> None:
        import pybullet as p

        c = self.world.client
        objects = {name: self.world.object_pose(name) for name in self.world.bodies}
        by_body = {b: name for name, b in self.world.bodies.items()}
        pads: dict[str, list[bool]] = {}
        for side, f in enumerate(self.body.fingers):
            for cp in p.getContactPoints(bodyA=self.body.body, linkIndexA=f, physicsClientId=c):
                name = by_body.get(cp[2])
                if name is not None and cp[9] > 0.0:
                    pads.setdefault(name, [False, False])[side] = True
        eye, forward, up = self.body.true_camera_pose()
        distractors = {name: tuple(p.getBasePositionAndOrientation(b, physicsClientId=c)[0])
                       for name, b in getattr(self.world, "distractors", {}).items()}
        self.entries[tag] = {"objects": objects, "base": self.body.true_base_pose(), "camera_eye": tuple(eye),
                             "camera": (tuple(eye), tuple(forward), tuple(up)),
                             "pads": {n: tuple(v) for n, v in pads.items()}, "distractors": distractors}

    def __getitem__(self, tag: str) -> dict:
        return self.entries[tag]

    def get(self, tag):
        return self.entries.get(tag) if tag else None
