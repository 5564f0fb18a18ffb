"""Let objects far from the robot sleep; wake those near any of its links before it moves.

World side (the simulator's own bookkeeping, nothing the robot's mind sees).  A resting object
costs the physics engine a set of contact constraints on every step; asleep it costs nothing.
The robot never sleeps (a sleeping robot stops answering its motors: that is how fingers
froze on a set-down mug when every body could sleep).  At least every MAX_CHUNK physics
steps, each object whose box comes within `margin` of the robot (two boxes: around its base,
and around its torso, head and arm links) is woken and kept awake while it stays near, so the
robot never meets an object that is asleep.  Everything else may fall asleep by the engine's
own test (nearly still for 2 s), and wakes when something awake touches it.

    sleeper = Sleeper(world.client, world.bodies, robot_body_id)
    sleeper.wake_near()        # before every MAX_CHUNK-th physics step (RobotBody.step);
                               # True when some object is near the robot
"""

from __future__ import annotations

import numpy as np

# Steps between two checks (RobotBody.step checks before every MAX_CHUNK-th step).  At
# 1/120 s that is 1/30 s, in which no link moves farther than MARGIN (the gripper, with every
# arm joint at its top speed at once, under 4 m/s; the base, 1 m/s).
MAX_CHUNK = 4
MARGIN = 0.15


class Sleeper:
    def __init__(self, client: int, bodies: dict, robot: int, margin: float = MARGIN):
        import pybullet as p

        self.p, self.client, self.robot, self.margin = p, client, robot, margin
        self.objects = set(bodies.values())
        links = [ln for ln in range(p.getNumJoints(robot, physicsClientId=client))
                 if p.getCollisionShapeData(robot, ln, physicsClientId=client)]
        # the links that move with the base (base, torso, head) by their own boxes: the base's
        # box alone (it can only meet what lies on the floor), the torso and head in a second;
        # the arm's links (they move fast and far) as spheres about their joints, in that second box
        info = {ln: p.getJointInfo(robot, ln, physicsClientId=client)[12].decode() for ln in links}
        self.base = [ln for ln in links if info[ln] == "base_link"]
        self.body = [ln for ln in links if info[ln] in ("torso_lift_link", "head_pan_link", "head_tilt_link")]
        self.arm = [ln for ln in links if ln not in self.base and ln not in self.body]
        radii = []
        for ln in self.arm:  # the farthest corner of the link's box from its frame's origin
            lo, hi = p.getAABB(robot, ln, physicsClientId=client)
            origin = np.asarray(p.getLinkState(robot, ln, physicsClientId=client)[4])
            corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
            radii.append(float(np.max(np.linalg.norm(corners - origin, axis=1))))
        self.arm_r = [r + margin for r in radii]
        self._arm_r = np.array(self.arm_r)[:, None]  # as a column, for the box's arithmetic
        for b in self.objects:
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)
        # the robot itself never sleeps: standing still, it would stop answering its motors
        # (fingers froze on a mug when everything could sleep)
        p.changeDynamics(robot, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=client)
        self.awake: set[int] = set()  # objects kept awake now (near the robot)
        self.wakes = 0  # how often an object came near and was woken (for benches)

    def _overlapping(self, lo, hi, out: set) -> None:
        for b, _ in self.p.getOverlappingObjects(lo, hi, physicsClientId=self.client) or ():
            if b in self.objects:
                out.add(b)

    def near(self) -> set[int]:
        """Body ids of the objects whose boxes overlap the robot's two boxes, grown by margin."""
        p, c, m = self.p, self.client, self.margin
        out: set[int] = set()
        for ln in self.base:
            lo, hi = p.getAABB(self.robot, ln, physicsClientId=c)
            self._overlapping([v - m for v in lo], [v + m for v in hi], out)
        # the arm's spheres and the torso's and head's boxes, as arrays (the same floats, the
        # same min and max, without a Python loop per coordinate)
        origins = np.array([s[4] for s in p.getLinkStates(self.robot, self.arm, physicsClientId=c)])
        boxes = np.array([p.getAABB(self.robot, ln, physicsClientId=c) for ln in self.body])  # [links, lo/hi, xyz]
        lo = np.minimum((origins - self._arm_r).min(axis=0), boxes[:, 0].min(axis=0) - m)
        hi = np.maximum((origins + self._arm_r).max(axis=0), boxes[:, 1].max(axis=0) + m)
        self._overlapping(lo.tolist(), hi.tolist(), out)
        return out

    def wake_near(self) -> bool:
        """Keep every object near the robot awake, let the others sleep; True when any is near."""
        p, c = self.p, self.client
        now = self.near()
        for b in now - self.awake:
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_WAKE_UP | p.ACTIVATION_STATE_DISABLE_SLEEPING,
                             physicsClientId=c)
            self.wakes += 1
        for b in self.awake - now:
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=c)
        self.awake = now
        return bool(now)
