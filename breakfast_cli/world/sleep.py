"""Let objects far from the robot sleep; wake those near any of its links before it moves.

World side (the simulator's own bookkeeping, nothing the robot's mind sees).  A resting object
costs the physics engine a set of contact constraints on every step; asleep it costs nothing.
The robot never sleeps (a sleeping robot stops answering its motors: that is how fingers
froze on a set-down mug when every body could sleep).  Before every stretch of steps each
object whose box comes within `margin` of the robot (two boxes: around its base links, and
around its arm, torso and head links) is woken and kept awake while it stays near, so the
robot never meets an object that is asleep.  Everything else may fall asleep by the engine's
own test (nearly still for 2 s), and wakes when something awake touches it.

    sleeper = Sleeper(world.client, world.bodies, robot_body_id)
    sleeper.wake_near()        # before each stretch of at most MAX_CHUNK steps (RobotBody.step);
                               # True when some object is near the robot
"""

from __future__ import annotations

# Steps between two checks (RobotBody.step cuts longer calls into stretches this long).  At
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
        # two boxes: the base's links (low: they can only meet what lies on the floor) and the rest
        low = [ln for ln in links if p.getAABB(robot, ln, physicsClientId=client)[1][2] < 0.5]
        self.groups = [low, [ln for ln in links if ln not in low]]
        for b in self.objects:
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)
        # the robot itself never sleeps: standing still, it would stop answering its motors
        # (fingers froze on a mug when everything could sleep)
        p.changeDynamics(robot, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=client)
        self.awake: set[int] = set()  # objects kept awake now (near the robot)
        self.wakes = 0  # how often an object came near and was woken (for benches)

    def near(self) -> set[int]:
        """Body ids of the objects whose boxes overlap the box around a group of robot links
        (each link's own current box), grown by margin."""
        p, c, m = self.p, self.client, self.margin
        out = set()
        for links in self.groups:
            boxes = [p.getAABB(self.robot, ln, physicsClientId=c) for ln in links]
            lo = [min(b[0][k] for b in boxes) - m for k in range(3)]
            hi = [max(b[1][k] for b in boxes) + m for k in range(3)]
            for b, _ in p.getOverlappingObjects(lo, hi, physicsClientId=c) or ():
                if b in self.objects:
                    out.add(b)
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
