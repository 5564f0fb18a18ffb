"""The robot's own model of itself and of its map, in a PyBullet client of its own.

The mind plans here, never in the world: the URDF placed at the ESTIMATED base pose with the
joints its encoders report, and the fixed furniture of its map (walls, table tops and legs:
what SLAM and a floor plan would give it, from the scene file), plus collision proxies of
what it has perceived (breakfast_cli.robot.grasping.PlanningScene).  IK, forward kinematics
(the believed TCP and camera poses) and collision checks all run on this copy; the world's
bodies are never touched.

    model = KinematicModel(scene)
    model.sync(base=(x, y, yaw), joints={"shoulder_pan": ..., ...})
    model.tcp_pose(), model.camera_pose()      # believed, in the map frame
    model.ik(pos, quat, ...) -> q | None       # damped least squares, checked by FK
    with model.saved_state(): model.set_arm_conf(q); ...    # planning sandbox
    model.close()
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from breakfast_cli.base.pb_client import connect_direct
from breakfast_cli.body.spec import ARM_JOINTS, BASE_JOINTS, IK_REST, URDF
from breakfast_cli.house.geometry import table_boxes, wall_boxes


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
        axis = np.sqrt(np.maximum((np.diag(r) + 1) / 2, 0.0))  # 180 degrees: axis from the diagonal
        return axis * math.pi
    return v * (angle / (2 * s))


def _box_body(p, client, half, pos, yaw=0.0) -> int:
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=list(half), physicsClientId=client)
    return p.createMultiBody(0.0, shape, -1, list(pos), p.getQuaternionFromEuler((0, 0, yaw)), physicsClientId=client)


class KinematicModel:
    def __init__(self, scene, urdf=URDF):
        self.client = connect_direct()  # first: it imports pybullet with its banner kept off the terminal
        import pybullet as p

        self.p = p
        c = self.client
        self.body = p.loadURDF(str(urdf), [0, 0, 0], useFixedBase=True, physicsClientId=c)
        self.joints: dict[str, int] = {}
        self.links: dict[str, int] = {}
        self.limits: dict[str, tuple[float, float]] = {}
        for j in range(p.getNumJoints(self.body, physicsClientId=c)):
            info = p.getJointInfo(self.body, j, physicsClientId=c)
            name, link = info[1].decode(), info[12].decode()
            self.links[link] = j
            if info[2] != p.JOINT_FIXED:
                self.joints[name] = j
                self.limits[name] = (info[8], info[9])
        self.movable = [self.joints[n] for n in self.joints]
        self.arm = [self.joints[n] for n in ARM_JOINTS]
        self.tcp = self.links["tcp_link"]
        self.camera_link = self.links["head_camera_link"]
        # the map's fixed furniture, collision shapes only (nothing is rendered here)
        self.static: list[int] = []
        self.table_bodies: dict[str, tuple[int, object]] = {}  # name -> (body, the table it was built as)
        for half, centre in wall_boxes(scene):
            self.static.append(_box_body(p, c, half, centre))
        for t in scene.tables.values():
            ct, st = math.cos(t.yaw), math.sin(t.yaw)
            parts = []
            for half, (lx, ly, lz) in table_boxes(t):
                pos = (t.center[0] + ct * lx - st * ly, t.center[1] + st * lx + ct * ly, lz)
                parts.append((half, pos))
            # one multi-shape body per table, like the world's
            shapes = [p.createCollisionShape(p.GEOM_BOX, halfExtents=list(h), physicsClientId=c) for h, _ in parts]
            body = p.createMultiBody(0.0, -1, -1, [0, 0, 0], [0, 0, 0, 1],
                                     linkMasses=[0.0] * len(parts), linkCollisionShapeIndices=shapes,
                                     linkVisualShapeIndices=[-1] * len(parts),
                                     linkPositions=[pos for _, pos in parts],
                                     linkOrientations=[p.getQuaternionFromEuler((0, 0, t.yaw))] * len(parts),
                                     linkInertialFramePositions=[[0, 0, 0]] * len(parts),
                                     linkInertialFrameOrientations=[[0, 0, 0, 1]] * len(parts),
                                     linkParentIndices=[0] * len(parts),
                                     linkJointTypes=[p.JOINT_FIXED] * len(parts),
                                     linkJointAxis=[[0, 0, 1]] * len(parts), physicsClientId=c)
            self.static.append(body)
            self.table_bodies[t.name] = (body, t)

    def move_table(self, table) -> None:
        """Put a table's collision body where the robot measured it (robot/table_survey.py): the
        body built at its marked pose, moved rigidly by the planar correction and the top's height."""
        body, built = self.table_bodies[table.name]
        dyaw = table.yaw - built.yaw
        c, s = math.cos(dyaw), math.sin(dyaw)
        # measured = T * built: T turns by dyaw about the map's origin, then translates
        tx = table.center[0] - (c * built.center[0] - s * built.center[1])
        ty = table.center[1] - (s * built.center[0] + c * built.center[1])
        self.p.resetBasePositionAndOrientation(body, [tx, ty, table.size[2] - built.size[2]],
                                               self.p.getQuaternionFromEuler((0, 0, dyaw)),
                                               physicsClientId=self.client)

    def close(self) -> None:
        with contextlib.suppress(Exception):
            self.p.disconnect(physicsClientId=self.client)

    # -- state -------------------------------------------------------------------------
    def sync(self, base, joints: dict[str, float]) -> None:
        """Place the model where the robot believes it is, with its joints as the encoders say."""
        p, c = self.p, self.client
        for name, v in zip(BASE_JOINTS, base):
            p.resetJointState(self.body, self.joints[name], float(v), 0.0, physicsClientId=c)
        for name, v in joints.items():
            p.resetJointState(self.body, self.joints[name], float(v), 0.0, physicsClientId=c)

    def q(self, name: str) -> float:
        return self.p.getJointState(self.body, self.joints[name], physicsClientId=self.client)[0]

    def arm_conf(self) -> tuple[float, ...]:
        return tuple(s[0] for s in self.p.getJointStates(self.body, self.arm, physicsClientId=self.client))

    def set_arm_conf(self, q) -> None:
        self.p.resetJointStatesMultiDof(self.body, self.arm, [[float(v)] for v in q], [[0.0]] * len(self.arm),
                                        physicsClientId=self.client)

    @contextlib.contextmanager
    def saved_state(self):
        """Restore every joint of the model on exit (a planning sandbox)."""
        p = self.p
        states = [p.getJointState(self.body, j, physicsClientId=self.client)[0] for j in self.movable]
        try:
            yield self
        finally:
            for j, pos in zip(self.movable, states):
                p.resetJointState(self.body, j, pos, 0.0, physicsClientId=self.client)

    def arm_limits(self):
        return [self.limits[n] for n in ARM_JOINTS]

    # -- kinematics --------------------------------------------------------------------
    def link_pose(self, link: int):
        s = self.p.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return tuple(s[4]), tuple(s[5])

    def tcp_pose(self):
        return self.link_pose(self.tcp)

    def camera_pose(self):
        """Believed head camera: (eye position, unit forward, unit up) in the map frame."""
        pos, quat = self.link_pose(self.camera_link)
        m = np.array(self.p.getMatrixFromQuaternion(quat)).reshape(3, 3)
        return tuple(pos), tuple(m[:, 0]), tuple(m[:, 2])

    def head_angles_for(self, target_xyz) -> tuple[float, float]:
        """Pan and tilt that point the head camera at a map point (approximately)."""
        p, c = self.p, self.client
        pan_pos = p.getLinkState(self.body, self.joints["head_pan"], physicsClientId=c)[4]
        yaw = _wrap(self.q("base_theta"))
        pan = _wrap(math.atan2(target_xyz[1] - pan_pos[1], target_xyz[0] - pan_pos[0]) - yaw)
        tilt_pos = p.getLinkState(self.body, self.joints["head_tilt"], physicsClientId=c)[4]
        horiz = math.hypot(target_xyz[0] - tilt_pos[0], target_xyz[1] - tilt_pos[1])
        tilt = math.atan2(tilt_pos[2] - target_xyz[2], horiz)
        return pan, tilt

    def ik(self, pos, quat, seeds=3, tol=0.005, rot_tol=0.06, rng=None, from_rest=False, free_axis=None,
           iters=60):
        """Arm angles putting the TCP at (pos, quat), or None.  Base, torso and head stay put.

        Damped least squares on the arm's 7 columns of the Jacobian, with joint limits, from
        the current arm (first from IK_REST, an elbow-up posture, with from_rest), then from
        random arm configurations, up to `seeds` starts.  `free_axis` (a unit vector) leaves
        the rotation about that axis free (a round object's grasp yaw).  Every answer is
        checked by forward kinematics.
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
