"""What the robot touched that it must not touch, measured after the fact from the truth.

The world watches the robot's links while it steps (a world-side observer: nothing flows
back to the robot) and keeps, per body, whether any robot link touched it; it also keeps
every object's and distractor's pose at the start.  After the setup:

    watch = ContactWatch(world, robot_body)       # at the start, before the robot moves
    watch.after_step()                            # from the hardware's step (world side)
    contacts = watch.summary(items)               # {"distractors", "other_objects",
                                                  #  "knocked_over", "moved", "obstacles_touched"}
    total = sum_contacts([day["contacts"], ...])  # a seed's or a run's sum

- distractors: distinct distractors (the scene's clutter) a robot link touched;
- other_objects: distinct catalog objects touched that the setup did not ask for;
- knocked_over: of those two kinds, how many ended tilted more than UPRIGHT_TOL from how
  they stood at the start (spheres excepted), touched or not;
- moved: how many ended more than MOVED_TOL (2 cm) from where they stood, touched or not;
- obstacles_touched: distinct floor obstacles (house/floor_obstacles.py: a bag, a chair) a
  robot link touched.

Contacts are sampled at every hardware step (every 2-6 physics steps of 1/120 s); a graze
shorter than that can go unseen.
"""

from __future__ import annotations

import math

import numpy as np

MOVED_TOL = 0.02  # m
UPRIGHT_TOL = math.radians(15)
from breakfast_cli.port.outcome import CONTACT_KEYS as KEYS, sum_contacts  # noqa: F401  (the JSON's, below both sides)


class ContactWatch:
    def __init__(self, world, body):
        self.world = world
        self.robot = body.body
        self.names = {b: n for n, b in world.bodies.items()}
        self.names.update({b: n for n, b in world.distractors.items()})
        self.obstacles = set(getattr(world, "obstacles", {}))
        self.names.update({b: n for n, b in getattr(world, "obstacles", {}).items()})
        self.start = {n: world.object_pose(n) for n in list(world.bodies) + list(world.distractors)}
        self.touched: set[str] = set()

    def after_step(self) -> None:
        import pybullet as p

        for cp in p.getContactPoints(bodyA=self.robot, physicsClientId=self.world.client):
            name = self.names.get(cp[2])
            if name is not None:
                self.touched.add(name)

    def summary(self, items) -> dict:
        """Counts for the setup that asked for `items` (what it did not ask for must stay put)."""
        import pybullet as p

        wanted = set(items)
        distractors = set(self.world.distractors)
        out = dict.fromkeys(KEYS, 0)
        out["distractors"] = len(self.touched & distractors)
        out["other_objects"] = len({n for n in self.touched
                                    if n not in distractors and n not in wanted and n not in self.obstacles})
        out["obstacles_touched"] = len(self.touched & self.obstacles)
        for name, (pos0, q0) in self.start.items():
            if name in wanted or (name not in distractors and self.world.is_parked(name)):
                continue
            pos, q = self.world.object_pose(name)
            if math.hypot(pos[0] - pos0[0], pos[1] - pos0[1]) > MOVED_TOL or abs(pos[2] - pos0[2]) > MOVED_TOL:
                out["moved"] += 1
            if not self._round(name):
                up0 = np.array(p.getMatrixFromQuaternion(q0)).reshape(3, 3)[:, 2]
                up = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)[:, 2]
                if math.acos(max(-1.0, min(1.0, float(up0 @ up)))) > UPRIGHT_TOL:
                    out["knocked_over"] += 1
        return out

    def _round(self, name: str) -> bool:
        if name in self.world.distractors:
            return self.world.scene.distractors[name].shape == "sphere"
        return self.world.catalog.get(name).shape == "sphere"
