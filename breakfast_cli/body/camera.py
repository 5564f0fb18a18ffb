"""Fetch's head RGB-D camera as the robot's design gives it: intrinsics, the pan/tilt head's
kinematics, camera poses and projection.  Plain geometry: no pybullet, no client, no truth.

    from breakfast_cli.body.camera import FETCH_HEAD, head_camera_pose, look_at, project

    pan, tilt = look_at(base_pose, target_xyz, torso=0.2)     # aim the head at a point
    pose = head_camera_pose(base_pose, pan, tilt, torso=0.2)  # CameraPose (world <- camera)

Frames follow OpenCV: camera x right, y down, z forward; pixel (u, v) with u along x.
`base_pose` is the mobile base (x, y, yaw) on the floor.  The head chain is Fetch's
(torso lift 0..0.386 m, head pan about z, head tilt about y, positive tilt looks down); at
torso 0 the camera is ~1.06 m above the floor.  The world renders frames from it
(breakfast_cli.world.camera); the robot predicts and corrects its own camera with it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Fetch head_camera geometry (URDF offsets, metres)
TORSO_Z = 0.37743
TORSO_X = -0.086875
PAN_OFFSET = (0.053125, 0.0, 0.603001)  # head_pan_joint in torso_lift_link
TILT_OFFSET = (0.14253, 0.0, 0.057999)  # head_tilt_joint in head_pan_link
CAMERA_OFFSET = (0.055, 0.0, 0.0225)  # camera in head_tilt_link
TORSO_RANGE = (0.0, 0.386)
PAN_RANGE = (-1.57, 1.57)
TILT_RANGE = (-0.76, 1.45)

MIN_RANGE, MAX_RANGE = 0.35, 4.0  # the depth sensor's working range (m)


@dataclass(frozen=True)
class Intrinsics:
    width: int = 640
    height: int = 480
    fx: float = 554.25  # 60 deg horizontal field of view, Fetch's head camera in simulation
    fy: float = 554.25

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2.0

    @property
    def cy(self) -> float:
        return (self.height - 1) / 2.0

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2 * math.atan(self.height / 2 / self.fy))


FETCH_HEAD = Intrinsics()
# The same sensor's QVGA mode (PrimeSense/Kinect-class cameras stream depth and colour at
# 320x240 as well as 640x480, OpenNI's QVGA output modes): the same field of view, half the
# focal length in pixels.  Its depth is the VGA disparity map downscaled, so the disparity
# keeps its native 1/8-pixel quantum (depth_noise).
FETCH_HEAD_QVGA = Intrinsics(width=320, height=240, fx=FETCH_HEAD.fx / 2, fy=FETCH_HEAD.fy / 2)
CAMERA_MODES = {"vga": FETCH_HEAD, "qvga": FETCH_HEAD_QVGA}


@dataclass(frozen=True)
class CameraPose:
    """world <- camera: a world point is R @ p_cam + t."""

    R: np.ndarray  # 3x3
    t: np.ndarray  # 3

    def to_world(self, pts_cam: np.ndarray) -> np.ndarray:
        return pts_cam @ self.R.T + self.t

    def to_camera(self, pts_world: np.ndarray) -> np.ndarray:
        return (np.asarray(pts_world) - self.t) @ self.R

    def as_dict(self) -> dict:
        return {"R": self.R.round(6).tolist(), "t": self.t.round(6).tolist()}

    @classmethod
    def from_eye_forward_up(cls, eye, forward, up) -> "CameraPose":
        """From an eye position, a forward (optical axis) and an up vector (e.g. Robot.camera_pose())."""
        z = np.asarray(forward, float)
        z = z / np.linalg.norm(z)
        up = np.asarray(up, float)
        y = -(up - z * (up @ z))
        y = y / np.linalg.norm(y)
        x = np.cross(y, z)
        return cls(np.stack([x, y, z], axis=1), np.asarray(eye, float))

    @classmethod
    def from_dict(cls, d) -> "CameraPose":
        return cls(np.asarray(d["R"], float).reshape(3, 3), np.asarray(d["t"], float).reshape(3))


@dataclass
class Frame:
    rgb: np.ndarray  # HxWx3 uint8
    depth: np.ndarray  # HxW float32 metres, 0 = no reading
    pose: CameraPose
    intrinsics: Intrinsics
    label_mask: np.ndarray | None = None  # HxW int body ids (scoring/training only)
    render_ms: float = 0.0
    index: int = -1  # the robot's frame counter (its truth is logged under "frame:<index>")

    def camera_doc(self) -> dict:
        """Its camera as files carry it: what `breakfast capture` writes per view, `perception
        export` per image, and `teach --camera` reads."""
        i = self.intrinsics
        return {"intrinsics": {"width": i.width, "height": i.height, "fx": i.fx, "fy": i.fy, "cx": i.cx, "cy": i.cy},
                "camera_pose": self.pose.as_dict()}

    def depth_mm(self) -> np.ndarray:
        """The depth as a 16-bit PNG holds it: millimetres, 0 = no reading."""
        return np.clip(np.round(self.depth * 1000.0), 0, 65535).astype(np.uint16)


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# optical frame axes expressed in the head (x forward, y left, z up) frame
_OPTICAL = np.array([[0, 0, 1.0], [-1.0, 0, 0], [0, -1.0, 0]])


def head_camera_pose(base_pose, pan: float = 0.0, tilt: float = 0.0, torso: float = 0.0) -> CameraPose:
    """The camera pose for a base pose (x, y, yaw) and head pan/tilt/torso (clamped to limits)."""
    x, y, yaw = base_pose
    pan = float(np.clip(pan, *PAN_RANGE))
    tilt = float(np.clip(tilt, *TILT_RANGE))
    torso = float(np.clip(torso, *TORSO_RANGE))
    r_base = _rz(yaw)
    pan_origin = np.array([x, y, 0.0]) + r_base @ np.array(
        [TORSO_X + PAN_OFFSET[0], 0.0, TORSO_Z + torso + PAN_OFFSET[2]])
    r_pan = r_base @ _rz(pan)
    tilt_origin = pan_origin + r_pan @ np.array(TILT_OFFSET)
    r_tilt = r_pan @ _ry(tilt)
    cam = tilt_origin + r_tilt @ np.array(CAMERA_OFFSET)
    return CameraPose(r_tilt @ _OPTICAL, cam)


def _axis_pitch(pose: CameraPose) -> float:
    z = pose.R[:, 2]
    return math.atan2(-z[2], math.hypot(z[0], z[1]))


def look_at(base_pose, target, torso: float = 0.0) -> tuple[float, float]:
    """Head (pan, tilt) that puts `target` (world xyz) on the optical axis."""
    target = np.asarray(target, float)
    pan, tilt = 0.0, 0.0
    for _ in range(4):  # the camera sits off the joint axes: a few fixed-point rounds
        pose = head_camera_pose(base_pose, pan, tilt, torso)
        x, y, yaw = base_pose
        local = _rz(yaw).T @ (target - np.array([x, y, 0.0]))
        pan_axis = np.array([TORSO_X + PAN_OFFSET[0], 0.0])
        pan = math.atan2(local[1] - pan_axis[1], local[0] - pan_axis[0])
        d = target - pose.t
        horiz = math.hypot(d[0], d[1])
        tilt += math.atan2(-d[2], horiz) - _axis_pitch(pose)
    return float(np.clip(pan, *PAN_RANGE)), float(np.clip(tilt, *TILT_RANGE))


def project(pose: CameraPose, intr: Intrinsics, pts_world) -> np.ndarray:
    """Pixel (u, v) and depth z of world points (N x 3) -> N x 3."""
    pc = pose.to_camera(np.atleast_2d(np.asarray(pts_world, float)))
    z = pc[:, 2]
    u = intr.fx * pc[:, 0] / z + intr.cx
    v = intr.fy * pc[:, 1] / z + intr.cy
    return np.stack([u, v, z], axis=1)
