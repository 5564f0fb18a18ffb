"""The user: their hands carry what the robot cannot grasp to its slot on the dining table,
and they tell the robot where it starts, by hand, as in RViz's "2D Pose Estimate"."""

from __future__ import annotations

import math

# A person's "2D Pose Estimate" in RViz: a click on the map for the position and a drag for
# the heading.  On a map at Fetch's navigation resolution (0.05 m a cell) shown to fit a room,
# a careful click lands within a couple of cells and a drag within a few degrees: we take
# 0.05 m per axis and 3 degrees (one standard deviation).  Our own estimate of a careful
# user, not a measured figure; it sits well inside the spread AMCL assumes for a pose given
# by hand (initial_cov: 0.5 m, 15 degrees; robot/localisation.py), so the filter's particles
# cover it and the laser pulls the belief in.
BY_HAND_SIGMA = (0.05, 0.05, math.radians(3.0))


def pose_by_hand(true_pose, seed: int):
    """The start pose a person tells the robot: the true one with a careful person's error."""
    import numpy as np

    rng = np.random.default_rng([int(seed), 0x2D9E])
    dx, dy, dyaw = rng.normal(0.0, 1.0, 3) * np.array(BY_HAND_SIGMA)
    x, y, yaw = (float(v) for v in true_pose)
    return (x + float(dx), y + float(dy), (yaw + float(dyaw) + math.pi) % (2 * math.pi) - math.pi)


class User:
    def __init__(self, world):
        self._world = world

    def bring(self, item: str, slot: int | None) -> None:
        dining = self._world.scene.dining
        if slot is not None and slot < len(dining.slots):
            pos, yaw = self._world.rest_pose(item, dining.name, dining.slots[slot])
            self._world.set_object_pose(item, (pos[0], pos[1], pos[2] + 0.002), yaw)
