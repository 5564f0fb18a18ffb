"""The robot as its own mind sees it: sensors and motors (a Hardware), a self-model, an estimate.

    robot = Robot(hardware, scene, localiser, camera_correction=None)   # a stored calibration
    robot.step(seconds=None, steps=None)   # let time pass (motors run, odometry and laser feed
                                           # the localiser)
    robot.base_pose() -> (x, y, yaw)       # the ESTIMATE (never the truth)
    robot.arm_conf(), robot.set_arm_conf(q), robot.saved_state()   # self-model (planning)
    robot.tcp_pose(), robot.camera_pose()  # believed, from the estimate and the encoders (the
                                           # camera with the calibration's correction, if any)
    robot.nominal_camera_pose()            # the camera where the URDF mounts it (calibration)
    robot.ik(pos, quat, ...)               # on the self-model
    robot.move_arm(path), robot.move_torso(h), robot.point_head(pan, tilt), robot.look_at(xyz)
    robot.open_gripper(), robot.close_gripper(), robot.gripper_width(), robot.gripper_state(),
    robot.holding()                        # the gripper action's feedback: position, effort, stalled
    robot.drive(v, w)                      # base velocity command (navigation's controller)
    robot.frame(mode="vga") -> Frame       # a head-camera frame with the BELIEVED camera pose
                                           # (also published: hw.publish("camera", ...))

`client`, `body`, `links` and `joints` are the self-model's (breakfast_cli.robot.model), so
collision checks written against them run in the robot's own client.  The model is synced
lazily from the encoders and the estimate after the hardware has stepped.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math

import numpy as np

from breakfast_cli.robot.model import KinematicModel
from breakfast_cli.body.spec import (ARM_JOINTS, ARM_MAX_VEL, FINGERS, GRIP_FORCE, GRIPPER_MAX, HEAD_JOINTS)

SENSED_JOINTS = ARM_JOINTS + ("torso_lift",) + HEAD_JOINTS + FINGERS
# an open finger held at its opening by its servo, loaded by a push of this many newtons
PUSHED_EFFORT = 5.0


class Robot:
    def __init__(self, hardware, scene, localiser, camera_correction: dict | None = None):
        self.hw = hardware
        self.localiser = localiser
        self.camera_correction = camera_correction  # breakfast_cli.robot.camera_correction
        self.model = KinematicModel(scene)
        self.client = self.model.client
        self.body = self.model.body
        self.links = self.model.links
        self.joints = self.model.joints
        self.limits = {n: lim for n, lim in hardware.joint_limits(self.model.joints).items()}
        self.targets: dict[str, float] = {}
        self._dirty = True
        self._in_sandbox = 0
        self._sync()
        self.targets.update({n: v for n, v in self._enc.items() if n not in FINGERS})

    def close(self) -> None:
        self.model.close()

    # -- time and belief ------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        return self.hw.sim_time

    @property
    def dt(self) -> float:
        return self.hw.dt

    def set_time_step(self, dt: float) -> None:
        self.hw.set_time_step(dt)

    def step(self, seconds: float | None = None, steps: int | None = None) -> None:
        n = steps if steps is not None else max(1, int(round(seconds / self.hw.dt)))
        self.hw.step(n)
        self.localiser.on_motion(self.hw)
        self._dirty = True

    def _sync(self) -> None:
        if self._in_sandbox:
            return
        self._enc = self.hw.encoders(SENSED_JOINTS)
        self.model.sync(self.localiser.pose(), {n: v for n, v in self._enc.items()})
        self._dirty = False

    def _fresh(self) -> None:
        if self._dirty:
            self._sync()

    def base_pose(self) -> tuple[float, float, float]:
        return tuple(self.localiser.pose())

    def q(self, name: str) -> float:
        self._fresh()
        return self.model.q(name)

    def encoder(self, name: str) -> float:
        self._fresh()
        return self._enc[name]

    # -- self-model ------------------------------------------------------------------------
    def arm_conf(self) -> tuple[float, ...]:
        self._fresh()
        return self.model.arm_conf()

    def set_arm_conf(self, q) -> None:
        self._fresh()
        self.model.set_arm_conf(q)

    @contextlib.contextmanager
    def saved_state(self):
        self._fresh()
        self._in_sandbox += 1
        try:
            with self.model.saved_state():
                yield self
        finally:
            self._in_sandbox -= 1

    def arm_limits(self):
        return self.model.arm_limits()

    def tcp_pose(self):
        self._fresh()
        return self.model.tcp_pose()

    def camera_pose(self):
        from breakfast_cli.robot.camera_correction import apply_correction

        return apply_correction(*self.nominal_camera_pose(), self.camera_correction)

    def nominal_camera_pose(self):
        self._fresh()
        return self.model.camera_pose()

    def link_pose(self, name: str):
        """A link's believed (position, quaternion) in the map, by forward kinematics."""
        self._fresh()
        return self.model.link_pose(self.links[name])

    def ik(self, *args, **kwargs):
        self._fresh()
        return self.model.ik(*args, **kwargs)

    def head_angles_for(self, target_xyz) -> tuple[float, float]:
        self._fresh()
        return self.model.head_angles_for(target_xyz)

    def frame(self, mode: str = "vga"):
        """A head-camera frame ("vga" 640x480 or "qvga" 320x240), stamped with where the robot
        believes its camera was."""
        from breakfast_cli.body.camera import CameraPose

        frame = self.hw.camera_frame(mode)
        frame = dataclasses.replace(frame, pose=CameraPose.from_eye_forward_up(*self.camera_pose()))
        # one way, for a recording: the camera (and base) it believes this frame was taken from
        self.hw.publish("camera", {"frame": frame.index, "base": self.base_pose(), **frame.camera_doc()})
        return frame

    # -- motors ----------------------------------------------------------------------------------
    def set_targets(self, values: dict[str, float]) -> None:
        self.targets.update(values)
        self.hw.set_joint_targets(values)

    def drive(self, v: float, w: float) -> None:
        self.hw.command_base(v, w)

    def settle_joints(self, names, tol=0.01, timeout=3.0) -> bool:
        """Step until the named joints' encoders reach their targets (bounded in sim seconds)."""
        t = 0.0
        while t < timeout:
            self.step(steps=4)
            t += 4 * self.dt
            enc = self.hw.encoders(names)
            if all(abs(enc[n] - self.targets[n]) < tol for n in names):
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
        # With nothing to watch between ticks, a segment's targets go to the hardware as one
        # stream (the port queues each tick's step with its targets: one round trip a segment,
        # as a trajectory goal is one message to a Fetch's arm controller); the belief is
        # brought up to date at the segment's end.  A port without streaming steps each tick.
        later = getattr(self.hw, "step_later", None) if stop_if is None else None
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
                if later is not None and i < n and t_used + 2 * self.dt <= timeout:
                    later(2)
                else:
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

    def look_at(self, target_xyz, timeout: float = 2.0) -> bool:
        return self.point_head(*self.head_angles_for(target_xyz), timeout=timeout)

    # -- gripper -------------------------------------------------------------------------------
    def gripper_width(self) -> float:
        return self.hw.gripper_width()

    def open_gripper(self, timeout: float = 1.0, width: float | None = None) -> float:
        """Relax the squeeze for a moment (the pads' stuck contacts let go), then open: fully,
        or to `width` (m between the fingers, within the stroke; a pre-grasp sized to the
        object)."""
        width = 2 * GRIPPER_MAX if width is None else min(2 * GRIPPER_MAX, max(0.01, float(width)))
        if self.gripper_width() < width - 0.01:
            self.hw.gripper_relax()
            self.step(steps=max(1, int(round(0.1 / self.dt))))
        self.opening = width
        self.hw.gripper_command(width / 2, GRIP_FORCE)
        t = 0.0
        while t < timeout and abs(self.gripper_width() - width) > 0.002:
            self.step(steps=4)
            t += 4 * self.dt
        return self.gripper_width()

    def close_gripper(self, timeout: float = 1.5, force: float = GRIP_FORCE) -> float:
        """Squeeze until the fingers stop moving (on an object) or close fully; returns the width."""
        self.hw.gripper_command(0.0, force)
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

    def gripper_state(self) -> dict:
        """The gripper action's feedback: {"position" (gap, m), "effort" (N), "stalled", "reached_goal"}."""
        return self.hw.gripper_state()

    def holding(self) -> bool:
        """What a Fetch's grasp check reads: the closing fingers held off their goal by
        something (the gap wider than the goal's tolerance and than a shut hand).  Not the
        `stalled` flag or the effort: a held object's fingers creep for a moment when the arm
        or the base swings it, and the simulated servo's effort reading swings with the
        contact solver from step to step; one reading taken then must not read as a drop."""
        g = self.hw.gripper_state()
        return not g["reached_goal"] and g["position"] > 0.006

    def pushed_open_fingers(self) -> bool:
        """The open fingers are pushed off their opening (a finger met something)."""
        g = self.hw.gripper_state()
        return g["effort"] >= PUSHED_EFFORT or g["position"] < getattr(self, "opening", 2 * GRIPPER_MAX) - 0.004
