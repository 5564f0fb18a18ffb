"""Fetch's head RGB-D camera: intrinsics, pan/tilt head kinematics, TinyRenderer, depth noise.

    from breakfast_cli.world.camera import FETCH_HEAD, head_camera_pose, look_at, render_rgbd

    pan, tilt = look_at(base_pose, target_xyz, torso=0.2)     # aim the head at a point
    pose = head_camera_pose(base_pose, pan, tilt, torso=0.2)  # CameraPose (world <- camera)
    frame = render_rgbd(world.client, pose, seed=7)           # Frame: rgb uint8 HxWx3, depth m

Frames follow OpenCV: camera x right, y down, z forward; pixel (u, v) with u along x.
`base_pose` is the mobile base (x, y, yaw) on the floor.  The head chain is Fetch's
(torso lift 0..0.386 m, head pan about z, head tilt about y, positive tilt looks down); at
torso 0 the camera is ~1.06 m above the floor.

The depth image is what a PrimeSense/Kinect-class structured-light sensor returns, in metres,
0 where there is no reading:
  - range limits (0.35 .. 4.0 m);
  - projector shadows: pixels the IR projector (7.5 cm beside the camera) cannot light,
    beside every near-to-far depth edge, computed from the scene's own disparity;
  - random dropout of pixels along depth edges;
  - axial noise, sigma(z) = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 (Nguyen et al. 2012, Kinect);
  - disparity quantised to 1/8 pixel (of the native 640x480 image, in the QVGA mode too).
The RGB image gets seeded lighting (light direction, colour, ambient/diffuse/specular
balance, shadows), an exposure gain and sensor noise.  `Frame.label_mask` (per-pixel body
ids) is filled only when asked for: it is for training labels and scoring, never an input
to perception.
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

BASELINE = 0.075  # projector-camera baseline of the structured-light sensor
MIN_RANGE, MAX_RANGE = 0.35, 4.0
NEAR, FAR = 0.1, 10.0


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


@dataclass(frozen=True)
class Lighting:
    direction: tuple[float, float, float]
    colour: tuple[float, float, float]
    ambient: float
    diffuse: float
    specular: float
    gain: float  # camera exposure
    noise: float  # RGB sensor noise sigma, in 0..255 units

    @classmethod
    def sample(cls, rng: np.random.Generator) -> "Lighting":
        az = rng.uniform(0, 2 * math.pi)
        el = rng.uniform(math.radians(35), math.radians(85))
        direction = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
        tint = rng.uniform(-0.06, 0.06)  # warm .. cool
        colour = (1.0 + tint, 1.0, 1.0 - tint)
        return cls(direction, colour, float(rng.uniform(0.45, 0.7)), float(rng.uniform(0.35, 0.6)),
                   float(rng.uniform(0.05, 0.3)), float(rng.uniform(0.88, 1.12)), float(rng.uniform(1.0, 3.0)))


NEUTRAL_LIGHT = Lighting((0.3, 0.2, 0.93), (1.0, 1.0, 1.0), 0.6, 0.5, 0.15, 1.0, 1.5)


def view_matrix(pose: CameraPose):
    import pybullet as p

    eye = pose.t
    forward = pose.R[:, 2]
    up = -pose.R[:, 1]
    return p.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())


def projection_matrix(intr: Intrinsics):
    import pybullet as p

    return p.computeProjectionMatrixFOV(intr.vfov_deg, intr.width / intr.height, NEAR, FAR)


def _neighbour_max_min(z: np.ndarray):
    """Max and min over each pixel's four neighbours (wrapping around at the borders, as
    np.roll does), from slices of one padded copy instead of eight rolled ones."""
    zp = np.pad(z, 1, mode="wrap")
    h, w = z.shape
    up, down = zp[0:h, 1:w + 1], zp[2:h + 2, 1:w + 1]
    left, right = zp[1:h + 1, 0:w], zp[1:h + 1, 2:w + 2]
    return (np.maximum(np.maximum(up, down), np.maximum(left, right)),
            np.minimum(np.minimum(up, down), np.minimum(left, right)))


def depth_noise(z: np.ndarray, intr: Intrinsics, rng: np.random.Generator) -> np.ndarray:
    """A Kinect/PrimeSense-class reading of the true z-depth image `z` (metres)."""
    z = z.astype(np.float64)
    w = z.shape[1]
    fb = intr.fx * BASELINE
    disp = fb / np.maximum(z, 1e-3)  # pixels
    # projector shadows: the projector sits BASELINE beside the camera; a pixel is unlit when
    # a nearer surface on its left reaches its projector column: some u' < u with
    # u' + disp(u') >= u + disp(u)
    cols = np.arange(w, dtype=np.float64)[None, :]
    p_right = cols + disp
    run = np.maximum.accumulate(p_right, axis=1)
    shadow = np.zeros_like(z, dtype=bool)
    shadow[:, 1:] = run[:, :-1] > p_right[:, 1:] + 0.5
    # depth edges: random dropout in a thin band
    zmax, zmin = _neighbour_max_min(z)
    edge = (zmax - zmin) > 0.02 + 0.02 * z
    drop = edge & (rng.random(z.shape) < 0.6)
    # axial noise and disparity quantisation
    sigma = 0.0012 + 0.0019 * (z - 0.4) ** 2
    noisy = z + rng.standard_normal(z.shape) * sigma
    d = fb / np.maximum(noisy, 1e-3)
    q = 8.0 * (FETCH_HEAD.fx / intr.fx)  # 1/8 of a native (VGA) pixel, in this image's pixels
    d = np.round(d * q) / q
    out = fb / np.maximum(d, 1e-6)
    out[(z < MIN_RANGE) | (z > MAX_RANGE) | shadow | drop] = 0.0
    return out.astype(np.float32)


def render_rgbd(client_id: int, pose: CameraPose, seed: int = 0, intrinsics: Intrinsics = FETCH_HEAD,
                lighting: Lighting | None = None, noise: bool = True, labels: bool = False) -> Frame:
    """Render one RGB-D frame with TinyRenderer (headless)."""
    import time

    import pybullet as p

    rng = np.random.default_rng(seed)
    light = lighting or Lighting.sample(rng)
    t0 = time.perf_counter()
    flags = 0 if labels else p.ER_NO_SEGMENTATION_MASK
    _, _, rgba, depth_buf, seg = p.getCameraImage(
        intrinsics.width, intrinsics.height, view_matrix(pose), projection_matrix(intrinsics),
        lightDirection=list(light.direction), lightColor=list(light.colour), lightDistance=5.0,
        shadow=0, lightAmbientCoeff=light.ambient, lightDiffuseCoeff=light.diffuse,
        lightSpecularCoeff=light.specular, renderer=p.ER_TINY_RENDERER, flags=flags,
        physicsClientId=client_id)
    shape = (intrinsics.height, intrinsics.width)
    rgb = np.asarray(rgba, dtype=np.uint8).reshape(shape + (4,))[:, :, :3].astype(np.float32)
    buf = np.asarray(depth_buf, dtype=np.float64).reshape(shape)
    z = FAR * NEAR / (FAR - (FAR - NEAR) * buf)
    if noise:
        rgb = rgb * light.gain + rng.standard_normal(rgb.shape).astype(np.float32) * light.noise
        depth = depth_noise(z, intrinsics, rng)
    else:
        depth = np.where((z >= MIN_RANGE) & (z <= MAX_RANGE), z, 0.0).astype(np.float32)
    rgb = np.clip(rgb, 0, 255).astype(np.uint8)
    mask = None
    if labels:
        s = np.asarray(seg, dtype=np.int64).reshape(shape)
        mask = np.where(s >= 0, s & ((1 << 24) - 1), -1)
    ms = (time.perf_counter() - t0) * 1000.0
    return Frame(rgb, depth, pose, intrinsics, mask, ms)


def project(pose: CameraPose, intr: Intrinsics, pts_world) -> np.ndarray:
    """Pixel (u, v) and depth z of world points (N x 3) -> N x 3."""
    pc = pose.to_camera(np.atleast_2d(np.asarray(pts_world, float)))
    z = pc[:, 2]
    u = intr.fx * pc[:, 0] / z + intr.cx
    v = intr.fy * pc[:, 1] / z + intr.cy
    return np.stack([u, v, z], axis=1)
