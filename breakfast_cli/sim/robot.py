"""A Fetch-like mobile manipulator in PyBullet (sim_scenes/robot/fetch_like.urdf).

The robot is data (a URDF of primitives); this module loads it and offers its
senses and motors.  Everything goes through motors and `step()`: the base
drives by its planar joint motors (base_x, base_y, base_theta), the arm and
torso by position servos with force limits, the gripper's two prismatic
fingers by force-limited position servos, so a grasp holds by contact and
friction only (no constraint welds an object to the hand).

Public API (every call takes the robot's own physicsClientId, no global client):

    robot = Robot(client_id, start=(x, y, yaw))
    robot.step(seconds)                 # advance physics; robot.sim_time counts simulated s
    robot.base_pose() -> (x, y, yaw)    # odometry from the base joints
    robot.arm_conf() -> tuple[7]        # joint angles, Fetch order (ARM_JOINTS)
    robot.set_arm_conf(q)               # teleport the arm (planning/collision checks only,
                                        # inside `robot.saved_state()`)
    robot.move_arm(path, ...)           # follow a joint path with the servos -> bool
    robot.move_torso(h), robot.point_head(pan, tilt), robot.look_at(xyz)
    robot.open_gripper(), robot.close_gripper() -> width (m)
    robot.gripper_width(), robot.finger_contacts() -> (left, right) contact counts
    robot.tcp_pose() -> (pos, quat)     # grasp centre between the finger pads
    robot.ik(pos, quat, seeds=3, from_rest=False, free_axis=None) -> q | None
                                        # damped-least-squares arm IK to a TCP pose, checked by
                                        # forward kinematics and joint limits
    robot.set_time_step(dt)             # physics step of this client (the executor uses 1/120 s)
    robot.camera_pose() -> (eye, forward, up)  # head camera, for the camera module
    with robot.saved_state(): ...       # restore every joint afterwards (planning sandbox)

Constants: ARM_JOINTS, SIDE (= TUCK = CARRY: the arm conf for driving and carrying, hand
beside the left shoulder above table height), WORK_TORSO, GRIPPER_MAX (half opening of the
fingers, m), GRIP_FORCE (N per finger).

Geometry (sim_scenes/robot/fetch_like.urdf): base radius 0.26 m; torso, head pan/tilt and
camera offsets as Fetch's URDF (so camera.head_camera_pose(base, pan, tilt, torso) equals
`CameraPose.from_eye_forward_up(*robot.camera_pose())`); shoulder 0.12 m ahead of the base
centre at 0.726 m + torso; upper arm 0.36 m, forearm 0.34 m, wrist to TCP 0.245 m; top-down
reach 0.55-0.85 m ahead of the base centre at table height with the torso at 0.30 m.
"""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import numpy as np

from breakfast_cli.resources import SCENES_DIR

URDF = SCENES_DIR / "robot" / "fetch_like.urdf"
ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "upperarm_roll", "elbow_flex", "forearm_roll", "wrist_flex",
              "wrist_roll")
BASE_JOINTS = ("base_x", "base_y", "base_theta")
FINGERS = ("l_finger", "r_finger")
GRIPPER_MAX = 0.055  # half opening (m): fingers 11 cm apart when open
GRIP_FORCE = 40.0  # N per finger (Fetch's gripper: about 60 N)
FINGER_FRICTION = 1.2
# finger pads 6 x 4 cm: wide enough that a held box's contact points spread and resist it
# twisting about the closing axis
PAD_CONTACT: dict = {}  # rigid pads (a compliant pad let a small box wedge between them)
# Driving and carrying posture: the hand beside the robot's left shoulder, pointing down, the
# TCP ~0.5 m left of the base centre and ~1.05 m up (torso at WORK_TORSO), so a held object
# hangs above table height and outside the camera's view.
SIDE = (1.55, -1.42, 0.0, 1.69, 0.0, 1.31, 0.0)
TUCK = SIDE
CARRY = SIDE
WORK_TORSO = 0.30
IK_REST = (0.0, -0.5, 0.0, 1.6, 0.0, 1.0, 0.0)  # preferred elbow-up reaching posture (IK null space)
ARM_FORCES = (120.0, 120.0, 80.0, 80.0, 60.0, 40.0, 40.0)
ARM_MAX_VEL = (1.25, 1.45, 1.57, 1.5, 1.57, 2.2, 2.2)


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _rotvec(r: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle) of a rotation matrix."""
    c = max(-1.0, min(1.0, (np.trace(r) - 1) / 2))
    angle = math.acos(c)
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    s = math.sin(angle)
    if s < 1e-6:
        if c > 0:
            return v / 2
        # 180 degrees: axis from the diagonal
        axis = np.sqrt(np.maximum((np.diag(r) + 1) / 2, 0.0))
        return axis * math.pi
    return v * (angle / (2 * s))


class Robot:
    def __init__(self, client_id: int, start=(0.0, 0.0, 0.0), urdf: Path | str = URDF):
        import pybullet as p

        self.p = p
        self.client = client_id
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
        self.movable = [j for j in range(p.getNumJoints(self.body, physicsClientId=client_id))
                        if p.getJointInfo(self.body, j, physicsClientId=client_id)[2] != p.JOINT_FIXED]
        self.arm = [self.joints[n] for n in ARM_JOINTS]
        self.tcp = self.links["tcp_link"]
        self.camera_link = self.links["head_camera_link"]
        self.fingers = [self.joints[n] for n in FINGERS]
        self.sim_time = 0.0
        self.dt = p.getPhysicsEngineParameters(physicsClientId=client_id)["fixedTimeStep"]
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
        self.reset(start)

    # -- state -------------------------------------------------------------------------
    def reset(self, base=(0.0, 0.0, 0.0), arm=TUCK, torso=WORK_TORSO, head=(0.0, 0.0)) -> None:
        """Put the robot somewhere at rest (start of an episode only, never mid-task)."""
        vals = {"base_x": base[0], "base_y": base[1], "base_theta": base[2], "torso_lift": torso,
                "head_pan": head[0], "head_tilt": head[1], "l_finger": GRIPPER_MAX, "r_finger": GRIPPER_MAX}
        vals.update(dict(zip(ARM_JOINTS, arm)))
        for name, v in vals.items():
            self.p.resetJointState(self.body, self.joints[name], v, 0.0, physicsClientId=self.client)
            self.targets[self.joints[name]] = v
        self._servo()

    def q(self, name: str) -> float:
        return self.p.getJointState(self.body, self.joints[name], physicsClientId=self.client)[0]

    def base_pose(self) -> tuple[float, float, float]:
        return (self.q("base_x"), self.q("base_y"), _wrap(self.q("base_theta")))

    def arm_conf(self) -> tuple[float, ...]:
        return tuple(s[0] for s in self.p.getJointStates(self.body, self.arm, physicsClientId=self.client))

    def set_arm_conf(self, q) -> None:
        for j, v in zip(self.arm, q):
            self.p.resetJointState(self.body, j, v, 0.0, physicsClientId=self.client)

    @contextlib.contextmanager
    def saved_state(self):
        """Restore every joint of the robot (and the servo targets) on exit."""
        p = self.p
        states = [p.getJointState(self.body, j, physicsClientId=self.client)[:2] for j in self.movable]
        targets = dict(self.targets)
        try:
            yield self
        finally:
            for j, (pos, vel) in zip(self.movable, states):
                p.resetJointState(self.body, j, pos, vel, physicsClientId=self.client)
            self.targets = targets

    def arm_limits(self):
        return [self.limits[n] for n in ARM_JOINTS]

    # -- kinematics ----------------------------------------------------------------------
    def link_pose(self, link: int):
        s = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return tuple(s[4]), tuple(s[5])

    def tcp_pose(self):
        return self.link_pose(self.tcp)

    def camera_pose(self):
        """Head camera: (eye position, unit forward, unit up) in the world."""
        pos, quat = self.link_pose(self.camera_link)
        m = np.array(self.p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        return tuple(pos), tuple(m[:, 0]), tuple(m[:, 2])

    def ik(self, pos, quat, seeds=3, tol=0.005, rot_tol=0.06, rng=None, from_rest=False, free_axis=None,
           iters=60):
        """Arm angles putting the TCP at (pos, quat), or None.  Base, torso and head stay put.

        Damped least squares on the arm's 7 columns of PyBullet's Jacobian, with joint limits,
        from the current arm (first from IK_REST, an elbow-up posture, with from_rest), then
        from random arm configurations, up to `seeds` starts.  `free_axis` (a world unit
        vector) leaves the rotation about that axis free (a round object's grasp yaw).
        Every answer is checked by forward kinematics.
        """
        rng = rng if rng is not None else np.random.default_rng(0)
        lows = np.array([lo for lo, _ in self.arm_limits()])
        highs = np.array([hi for _, hi in self.arm_limits()])
        r_t = np.array(self.p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        pos = np.asarray(pos, float)
        proj = None
        if free_axis is not None:
            a = np.asarray(free_axis, float) / np.linalg.norm(free_axis)
            proj = np.eye(3) - np.outer(a, a)
        with self.saved_state():
            starts = ([IK_REST] if from_rest else []) + [self.arm_conf()]
            starts += [tuple(rng.uniform(lows, highs)) for _ in range(max(0, seeds - len(starts)))]
            for start in starts[:max(seeds, 1) + (1 if from_rest else 0)]:
                q = np.clip(np.array(start, float), lows, highs)
                for _ in range(iters):
                    self.set_arm_conf(q)
                    cp, cq = self.tcp_pose()
                    e_pos = pos - np.asarray(cp)
                    r_c = np.array(self.p.getMatrixFromQuaternion(cq)).reshape(3, 3)
                    e_rot = _rotvec(r_t @ r_c.T)
                    if proj is not None:
                        e_rot = proj @ e_rot
                    if np.linalg.norm(e_pos) < tol * 0.3 and np.linalg.norm(e_rot) < rot_tol * 0.3:
                        break
                    jl, ja = self._arm_jacobian()
                    if proj is not None:
                        ja = proj @ ja
                    jac = np.vstack([jl, 0.3 * ja])
                    err = np.concatenate([e_pos, 0.3 * e_rot])
                    lam = 0.02
                    dq = jac.T @ np.linalg.solve(jac @ jac.T + lam * lam * np.eye(6), err)
                    step = np.max(np.abs(dq))
                    if step > 0.3:
                        dq *= 0.3 / step
                    q = np.clip(q + dq, lows, highs)
                self.set_arm_conf(q)
                err, rerr = self._pose_error(pos, quat, proj)
                if err < tol and rerr < rot_tol:
                    return tuple(float(v) for v in q)
        return None

    def _arm_jacobian(self):
        p = self.p
        states = p.getJointStates(self.body, self.movable, physicsClientId=self.client)
        qs = [s[0] for s in states]
        zeros = [0.0] * len(qs)
        jl, ja = p.calculateJacobian(self.body, self.tcp, [0, 0, 0], qs, zeros, zeros, physicsClientId=self.client)
        cols = [self.movable.index(j) for j in self.arm]
        return np.asarray(jl)[:, cols], np.asarray(ja)[:, cols]

    def _pose_error(self, pos, quat, proj=None):
        cp, cq = self.tcp_pose()
        err = float(np.linalg.norm(np.subtract(cp, pos)))
        r_t = np.array(self.p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        r_c = np.array(self.p.getMatrixFromQuaternion(cq)).reshape(3, 3)
        e = _rotvec(r_t @ r_c.T)
        if proj is not None:
            e = proj @ e
        return err, float(np.linalg.norm(e))

    # -- motors ----------------------------------------------------------------------------
    def _servo(self) -> None:
        p = self.p
        for name, j in self.joints.items():
            if j not in self.targets:
                continue
            if name in FINGERS:
                continue
            if name in BASE_JOINTS:
                continue
            k = self.arm.index(j) if j in self.arm else None
            force = ARM_FORCES[k] if k is not None else (1500.0 if name == "torso_lift" else 20.0)
            p.setJointMotorControl2(self.body, j, p.POSITION_CONTROL, targetPosition=self.targets[j], force=force,
                                    positionGain=0.3, velocityGain=1.0, physicsClientId=self.client)
        for name in BASE_JOINTS:
            j = self.joints[name]
            p.setJointMotorControl2(self.body, j, p.POSITION_CONTROL, targetPosition=self.targets[j], force=3000.0,
                                    positionGain=0.3, velocityGain=1.0, physicsClientId=self.client)

    def set_targets(self, values: dict[str, float]) -> None:
        for name, v in values.items():
            self.targets[self.joints[name]] = v
        self._servo()

    def set_time_step(self, dt: float) -> None:
        """Change the physics time step of this robot's client (and the robot's clock)."""
        self.p.setTimeStep(dt, physicsClientId=self.client)
        self.dt = dt

    def step(self, seconds: float | None = None, steps: int | None = None) -> None:
        n = steps if steps is not None else max(1, int(round(seconds / self.dt)))
        for _ in range(n):
            self.p.stepSimulation(physicsClientId=self.client)
        self.sim_time += n * self.dt

    def settle_joints(self, names, tol=0.01, timeout=3.0) -> bool:
        """Step until the named joints reach their targets (bounded by `timeout` sim seconds)."""
        idx = [self.joints[n] for n in names]
        t = 0.0
        while t < timeout:
            self.step(steps=4)
            t += 4 * self.dt
            if all(abs(self.p.getJointState(self.body, j, physicsClientId=self.client)[0] - self.targets[j]) < tol
                   for j in idx):
                return True
        return False

    def move_arm(self, path, speed: float = 1.0, timeout: float = 20.0, settle_tol: float = 0.02,
                 stop_if=None) -> bool:
        """Follow a joint-space path (list of 7-vectors) with velocity-limited servo targets.

        `stop_if()` (e.g. touch on the finger pads) is polled every tick: when it turns true the
        arm holds where it is and move_arm returns False.
        """
        path = [tuple(q) for q in path]
        if not path:
            return True
        cur = np.array(self.arm_conf())
        vmax = np.array(ARM_MAX_VEL) * speed
        t_used = 0.0
        for goal in path:
            goal = np.array(goal)
            # smoothstep timing per segment: zero velocity at each waypoint, peak 1.5x mean,
            # so a held object feels no jerk where the path bends
            dur = 1.5 * float(np.max(np.abs(goal - cur) / vmax))
            n = max(1, int(math.ceil(dur / self.dt / 2)))
            for i in range(1, n + 1):
                s = i / n
                s = s * s * (3 - 2 * s)
                q = cur + (goal - cur) * s
                self.set_targets(dict(zip(ARM_JOINTS, q)))
                self.step(steps=2)
                t_used += 2 * self.dt
                if stop_if is not None and stop_if():
                    self.set_targets(dict(zip(ARM_JOINTS, self.arm_conf())))
                    self.step(steps=2)
                    return False
                if t_used > timeout:
                    return False
            cur = goal
        return self.settle_joints(ARM_JOINTS, tol=settle_tol, timeout=2.0)

    def move_torso(self, height: float, timeout: float = 8.0) -> bool:
        lo, hi = self.limits["torso_lift"]
        self.set_targets({"torso_lift": min(max(height, lo), hi)})
        return self.settle_joints(["torso_lift"], tol=0.005, timeout=timeout)

    def point_head(self, pan: float, tilt: float, timeout: float = 2.0) -> bool:
        lp, hp = self.limits["head_pan"]
        lt, ht = self.limits["head_tilt"]
        self.set_targets({"head_pan": min(max(pan, lp), hp), "head_tilt": min(max(tilt, lt), ht)})
        return self.settle_joints(["head_pan", "head_tilt"], tol=0.01, timeout=timeout)

    def head_angles_for(self, target_xyz) -> tuple[float, float]:
        """Pan and tilt that point the head camera at a world point (approximately)."""
        p = self.p
        pan_pos, _ = self.link_pose(self.joints["head_pan"])
        pan_pos = p.getLinkState(self.body, self.joints["head_pan"], physicsClientId=self.client)[4]
        x, y, yaw = self.base_pose()
        dx, dy = target_xyz[0] - pan_pos[0], target_xyz[1] - pan_pos[1]
        pan = _wrap(math.atan2(dy, dx) - yaw)
        tilt_pos = p.getLinkState(self.body, self.joints["head_tilt"], physicsClientId=self.client)[4]
        horiz = math.hypot(target_xyz[0] - tilt_pos[0], target_xyz[1] - tilt_pos[1])
        tilt = math.atan2(tilt_pos[2] - target_xyz[2], horiz)
        return pan, tilt

    def look_at(self, target_xyz, timeout: float = 2.0) -> bool:
        return self.point_head(*self.head_angles_for(target_xyz), timeout=timeout)

    # -- gripper -----------------------------------------------------------------------------
    def gripper_width(self) -> float:
        return sum(self.p.getJointState(self.body, f, physicsClientId=self.client)[0] for f in self.fingers)

    def _finger_cmd(self, target: float, force: float) -> None:
        for f in self.fingers:
            self.targets[f] = target
            self.p.setJointMotorControl2(self.body, f, self.p.POSITION_CONTROL, targetPosition=target, force=force,
                                         maxVelocity=0.1, physicsClientId=self.client)

    def open_gripper(self, timeout: float = 1.0) -> float:
        """Relax the squeeze for a moment (the pads' stuck contacts let go), then open."""
        if self.gripper_width() < 2 * GRIPPER_MAX - 0.01:
            for f in self.fingers:
                self.p.setJointMotorControl2(self.body, f, self.p.VELOCITY_CONTROL, targetVelocity=0.0, force=0.5,
                                             physicsClientId=self.client)
            self.step(steps=max(1, int(round(0.1 / self.dt))))
        self._finger_cmd(GRIPPER_MAX, GRIP_FORCE)
        t = 0.0
        while t < timeout and self.gripper_width() < 2 * GRIPPER_MAX - 0.002:
            self.step(steps=4)
            t += 4 * self.dt
        return self.gripper_width()

    def close_gripper(self, timeout: float = 1.5, force: float = GRIP_FORCE) -> float:
        """Squeeze until the fingers stop moving (on an object) or close fully; returns the width."""
        self._finger_cmd(0.0, force)
        t, last = 0.0, self.gripper_width()
        still = 0
        while t < timeout:
            self.step(steps=6)
            t += 6 * self.dt
            w = self.gripper_width()
            still = still + 1 if abs(w - last) < 2e-4 else 0
            last = w
            if still >= 3 or w < 0.002:
                break
        return self.gripper_width()

    def finger_contacts(self) -> tuple[int, int]:
        """Touch sensing: contact points on each finger pad with anything outside the robot."""
        out = []
        for f in self.fingers:
            pts = self.p.getContactPoints(bodyA=self.body, linkIndexA=f, physicsClientId=self.client)
            out.append(sum(1 for c in pts if c[2] != self.body and c[9] > 0.0))
        return tuple(out)

    def holding(self) -> bool:
        """Proprioception + touch: both pads touch something and the fingers are not shut."""
        left, right = self.finger_contacts()
        return left > 0 and right > 0 and self.gripper_width() > 0.006
