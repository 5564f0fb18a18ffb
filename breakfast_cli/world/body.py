"""The robot's physical body in the world: the Fetch-like URDF, its motors and raw sensors.

This is world-side: it knows where the body truly is.  The robot's mind never holds a
RobotBody; it gets a `Hardware` (breakfast_cli.world.hardware) that passes on sensor readings
and motor commands only.

    body = RobotBody(client_id, start=(x, y, yaw), flaws=RobotFlaws.none())
    body.step(steps)                       # advance physics; body.sim_time counts simulated s
                                           # (steps merge two by two while only the robot moves)
    body.every(0.5, fn)                    # world side: fn(sim_time) every 0.5 simulated s of
                                           # stepping (a video's frames); body.every(None, None) stops
    body.every(0.2, fn, key="dataset")     # another timer beside it, by its own key
    body.set_joint_targets({"shoulder_pan": 0.3, "head_pan": 0.1, ...})   # position servos
    body.command_base(v, w)                # forward speed (m/s) and turn rate (rad/s), robot frame
    body.finger_command(target, force), body.finger_relax()
    body.encoders(names) -> {name: reading}          # head readings carry the encoder flaws
    body.finger_contacts() -> (left, right)          # touch on each pad
    body.gripper_width() -> m
    body.true_base_pose(), body.true_camera_pose()   # ground truth: world side only

Everything moves through motors and `step()`: the base by velocity motors on its planar joints
(base_x, base_y, base_theta) turning the commanded robot-frame (v, w) into world motion with
the body's own heading (the wheels' physics), and holding position when stopped; the arm and
torso by force-limited position servos; the two prismatic fingers by force-limited servos,
geared to each other.  A grasp holds by contact and friction only: nothing welds an object
to the hand.

Head flaws (breakfast_cli.world.flaws): an encoder reads the true angle plus its offset, and
the output lags the motor by half the backlash against the last direction of travel, so the
head settles where the mind did not quite ask while its encoders say it did.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.body.spec import (ARM_FORCES, ARM_JOINTS, BASE_JOINTS, BOARD_LINK, FINGER_FRICTION, FINGERS,
                                      GRIPPER_MAX, TUCK, URDF, WORK_TORSO)
from breakfast_cli.world.calibration_target import print_card
from breakfast_cli.world.flaws import RobotFlaws
from breakfast_cli.world.sleep import MAX_CHUNK

# While the base drives and nothing but the robot moves nearby, this many physics steps go as
# one: the base's velocity motors and the arm holding its posture need no finer step; grasps,
# contacts and the arm's own motions keep the executor's step.
COARSE = 2

BASE_FORCE = 3000.0  # N: the base's drive never stalls on a table-top object


class RobotBody:
    def __init__(self, client_id: int, start=(0.0, 0.0, 0.0), flaws: RobotFlaws | None = None, urdf=URDF):
        import pybullet as p

        self.p = p
        self.client = client_id
        self.flaws = flaws or RobotFlaws.none()
        self.body = p.loadURDF(str(urdf), [0, 0, 0], useFixedBase=True, physicsClientId=client_id,
                               flags=p.URDF_USE_INERTIA_FROM_FILE)
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        self.limits: dict[str, tuple[float, float]] = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=client_id)):
            info = p.getJointInfo(self.body, j, physicsClientId=client_id)
            name, link = info[1].decode(), info[12].decode()
            self.links[link] = j
            if info[2] != p.JOINT_FIXED:
                self.joints[name] = j
                self.limits[name] = (info[8], info[9])
        self.arm = [self.joints[n] for n in ARM_JOINTS]
        print_card(client_id, self.body, self.links[BOARD_LINK])  # the checker on the calibration card
        self.camera_link = self.links["head_camera_link"]
        self.tcp = self.links["tcp_link"]
        self.fingers = [self.joints[n] for n in FINGERS]
        self.base_joints = [self.joints[n] for n in BASE_JOINTS]
        # the servoed joints (arm, torso, head) and each one's motor force, for one motor call
        self._servo_force = {}
        for name, j in self.joints.items():
            if name in FINGERS or name in BASE_JOINTS:
                continue
            k = self.arm.index(j) if j in self.arm else None
            self._servo_force[name] = ARM_FORCES[k] if k is not None else (1500.0 if name == "torso_lift" else 20.0)
        self.sim_time = 0.0
        self.dt = p.getPhysicsEngineParameters(physicsClientId=client_id)["fixedTimeStep"]
        self._engine_dt = self.dt  # the step the engine is set to now (COARSE * dt while merging)
        for f in self.fingers:
            p.changeDynamics(self.body, f, lateralFriction=FINGER_FRICTION, spinningFriction=0.003,
                             frictionAnchor=1, physicsClientId=client_id)
        # the two fingers are geared to each other (one motor's worth of mechanism, as in a
        # parallel gripper): a held object stays centred between them.  Robot-internal only.
        l_f, r_f = self.fingers
        self.finger_gear = p.createConstraint(self.body, l_f, self.body, r_f, p.JOINT_GEAR, [0, 1, 0], [0, 0, 0],
                                              [0, 0, 0], physicsClientId=client_id)
        p.changeConstraint(self.finger_gear, gearRatio=-1, erp=0.2, maxForce=200, physicsClientId=client_id)
        self.targets: dict[int, float] = {}
        self._base_cmd = (0.0, 0.0)
        self._head_dir = {"head_pan": 0.0, "head_tilt": 0.0}  # sign of the last commanded move
        self.sleeper = None  # world side: a breakfast_cli.world.sleep.Sleeper to call before each stretch
        self._since_wake_check = 0
        self._near = True  # whether an object was near the robot at the last check
        self.physics_steps = 0  # engine steps taken (fewer than dt steps when they merge)
        self._timers: dict = {}  # key -> [next simulated time, interval, fn]: see every()
        self._timer = None  # the soonest of them (None: no timer)
        self.reset(start)

    # -- set-up ---------------------------------------------------------------------------
    def reset(self, base=(0.0, 0.0, 0.0), arm=TUCK, torso=WORK_TORSO, head=(0.0, 0.0)) -> None:
        """Put the robot somewhere at rest (start of an episode only, never mid-task)."""
        vals = {"base_x": base[0], "base_y": base[1], "base_theta": base[2], "torso_lift": torso,
                "head_pan": head[0], "head_tilt": head[1], "l_finger": GRIPPER_MAX, "r_finger": GRIPPER_MAX}
        vals.update(dict(zip(ARM_JOINTS, arm)))
        for name, v in vals.items():
            self.p.resetJointState(self.body, self.joints[name], v, 0.0, physicsClientId=self.client)
            self.targets[self.joints[name]] = v
        self._servo()
        self.command_base(0.0, 0.0)

    # -- clock ------------------------------------------------------------------------------
    def set_time_step(self, dt: float) -> None:
        self.p.setTimeStep(dt, physicsClientId=self.client)
        self.dt = self._engine_dt = dt

    def step(self, steps: int = 1) -> None:
        """`steps` physics steps of dt.  With a sleeper, what is near the robot is woken at
        least every MAX_CHUNK steps, and while the base drives with nothing near it (no object
        in the hand or within reach: only the robot moves) COARSE steps go as one."""
        p = self.p
        moving = self._base_cmd != (0.0, 0.0)
        n = max(1, int(steps))
        k = 0
        while k < n:
            merge = 1
            if self.sleeper is not None:
                if self._since_wake_check >= MAX_CHUNK:
                    self._since_wake_check = 0
                if self._since_wake_check == 0:
                    self._near = self.sleeper.wake_near()
                if (moving and not self._near and n - k >= COARSE
                        and self._since_wake_check + COARSE <= MAX_CHUNK):
                    merge = COARSE
                self._since_wake_check += merge
            self._physics_dt(merge * self.dt)
            if moving:
                self._drive_base()
            p.stepSimulation(physicsClientId=self.client)
            self.physics_steps += 1
            k += merge
            if self._timer is not None and self.sim_time + k * self.dt >= self._timer[0] - 1e-9:
                self._fire(self.sim_time + k * self.dt)
        self._physics_dt(self.dt)
        self.sim_time += n * self.dt

    def every(self, interval: float | None, fn, key: str = "default") -> None:
        """Call ``fn(sim_time)`` each time another ``interval`` simulated seconds have been
        stepped (world side only: a recorder; it must not step or move anything).  Each ``key``
        holds one timer (a video's and a dataset's run side by side); ``interval`` None stops it."""
        if interval is None:
            self._timers.pop(key, None)
        else:
            self._timers[key] = [self.sim_time + interval, float(interval), fn]
        self._soonest()

    def _soonest(self) -> None:
        self._timer = min(self._timers.values(), key=lambda tm: tm[0]) if self._timers else None

    def _fire(self, t: float) -> None:
        for timer in sorted(self._timers.values(), key=lambda tm: tm[0]):  # in the order they fall due
            if timer[0] > t + 1e-9:
                continue
            while timer[0] <= t + 1e-9:  # one call however many intervals a merged step crossed
                timer[0] += timer[1]
            timer[2](t)
        self._soonest()

    def _physics_dt(self, dt: float) -> None:
        if dt != self._engine_dt:
            self.p.setTimeStep(dt, physicsClientId=self.client)
            self._engine_dt = dt

    # -- motors -------------------------------------------------------------------------------
    def _servo(self, names=None) -> None:
        """The position servos of `names` (default all) at their targets: one motor call for all."""
        names = [n for n in (names or self.joints) if n in self._servo_force and self.joints[n] in self.targets]
        if not names:
            return
        ids = [self.joints[n] for n in names]
        self.p.setJointMotorControlArray(self.body, ids, self.p.POSITION_CONTROL,
                                         targetPositions=[self.targets[j] for j in ids],
                                         forces=[self._servo_force[n] for n in names],
                                         positionGains=[0.3] * len(ids), velocityGains=[1.0] * len(ids),
                                         physicsClientId=self.client)

    def set_joint_targets(self, values: dict[str, float]) -> None:
        """Position targets for arm, torso and head joints, as the robot's encoders count them."""
        for name, v in values.items():
            if name in BASE_JOINTS or name in FINGERS:
                raise ValueError(f"{name} is not a position-servoed joint")
            self.targets[self.joints[name]] = self._physical_target(name, float(v))
        self._servo(list(values))

    def _physical_target(self, name: str, commanded: float) -> float:
        f = self.flaws
        if name not in ("head_pan", "head_tilt") or f.ideal:
            return commanded
        offset, play = (f.pan_offset, f.pan_backlash) if name == "head_pan" else (f.tilt_offset, f.tilt_backlash)
        motor = commanded - offset  # the servo drives its encoder to the commanded count
        last = self.targets.get(self.joints[name])
        if last is not None:
            delta = motor - (last + self._head_dir[name] * play / 2)
            if abs(delta) > 1e-9:
                self._head_dir[name] = 1.0 if delta > 0 else -1.0
        # the output shaft lags the motor by half the play against the direction of travel
        return motor - self._head_dir[name] * play / 2

    def command_base(self, v: float, w: float) -> None:
        """Forward speed and turn rate in the robot's own frame; (0, 0) brakes and holds."""
        p = self.p
        self._base_cmd = (float(v), float(w))
        if self._base_cmd == (0.0, 0.0):  # the motors' own brake: hold where the base is now
            ids = self.base_joints
            pos = [s[0] for s in p.getJointStates(self.body, ids, physicsClientId=self.client)]
            p.setJointMotorControlArray(self.body, ids, p.POSITION_CONTROL, targetPositions=pos,
                                        forces=[BASE_FORCE] * 3, positionGains=[0.3] * 3, velocityGains=[1.0] * 3,
                                        physicsClientId=self.client)
        else:
            self._drive_base()

    def _drive_base(self) -> None:
        p = self.p
        v, w = self._base_cmd
        theta = p.getJointState(self.body, self.base_joints[2], physicsClientId=self.client)[0]
        p.setJointMotorControlArray(self.body, self.base_joints, p.VELOCITY_CONTROL,
                                    targetVelocities=[v * math.cos(theta), v * math.sin(theta), w],
                                    forces=[BASE_FORCE] * 3, physicsClientId=self.client)

    def finger_command(self, target: float, force: float, max_velocity: float = 0.1) -> None:
        for f in self.fingers:
            self.targets[f] = target
            self.p.setJointMotorControl2(self.body, f, self.p.POSITION_CONTROL, targetPosition=target, force=force,
                                         maxVelocity=max_velocity, physicsClientId=self.client)

    def finger_relax(self, force: float = 0.5) -> None:
        """Let the squeeze go (a weak velocity hold): the pads' stuck contacts let go."""
        for f in self.fingers:
            self.p.setJointMotorControl2(self.body, f, self.p.VELOCITY_CONTROL, targetVelocity=0.0, force=force,
                                         physicsClientId=self.client)

    # -- raw sensors ------------------------------------------------------------------------------
    def encoders(self, names) -> dict[str, float]:
        """Joint encoder readings; the head's carry their offset and the motor side of the play."""
        p = self.p
        out = {}
        states = p.getJointStates(self.body, [self.joints[n] for n in names], physicsClientId=self.client)
        f = self.flaws
        for name, s in zip(names, states):
            v = s[0]
            if name in ("head_pan", "head_tilt") and not f.ideal:
                offset, play = (f.pan_offset, f.pan_backlash) if name == "head_pan" else (f.tilt_offset,
                                                                                          f.tilt_backlash)
                v = v + self._head_dir[name] * play / 2 + offset
            out[name] = v
        return out

    def gripper_width(self) -> float:
        return sum(self.p.getJointState(self.body, f, physicsClientId=self.client)[0] for f in self.fingers)

    def gripper_reading(self) -> tuple[float, float, float]:
        """(gap m, fastest finger's speed m/s, mean motor force N) of the two fingers."""
        states = self.p.getJointStates(self.body, list(self.fingers), physicsClientId=self.client)
        return (sum(s[0] for s in states), max(abs(s[1]) for s in states),
                sum(abs(s[3]) for s in states) / len(states))

    def finger_contacts(self) -> tuple[int, int]:
        """Touch sensing: contact points on each finger pad with anything outside the robot."""
        out = []
        for f in self.fingers:
            pts = self.p.getContactPoints(bodyA=self.body, linkIndexA=f, physicsClientId=self.client)
            out.append(sum(1 for c in pts if c[2] != self.body and c[9] > 0.0))
        return tuple(out)

    # -- ground truth (world side: physics, rendering, scoring) ---------------------------------------
    def true_base_pose(self) -> tuple[float, float, float]:
        p = self.p
        x, y, th = (s[0] for s in p.getJointStates(self.body, self.base_joints, physicsClientId=self.client))
        return (x, y, (th + math.pi) % (2 * math.pi) - math.pi)

    def link_pose(self, link: int):
        s = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return tuple(s[4]), tuple(s[5])

    def true_tcp_pose(self):
        return self.link_pose(self.tcp)

    def true_camera_pose(self):
        """The camera's true (eye, forward, up): its link as mounted, then the extrinsic error."""
        pos, quat = self.link_pose(self.camera_link)
        m = np.array(self.p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        if self.flaws.ideal:
            return tuple(pos), tuple(m[:, 0]), tuple(m[:, 2])
        # link frame: x forward, y left, z up; optical frame: x right, y down, z forward
        opt = np.column_stack([-m[:, 1], -m[:, 2], m[:, 0]])
        r_true = opt @ self.flaws.camera_rotation()
        eye = np.asarray(pos) + opt @ np.asarray(self.flaws.camera_xyz)
        forward, up = r_true[:, 2], -r_true[:, 1]
        return tuple(eye), tuple(forward), tuple(up)
