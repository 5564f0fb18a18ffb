"""The head camera in the simulated world: TinyRenderer frames with a structured-light depth
sensor's faults and seeded lighting.  The camera's geometry (intrinsics, head kinematics,
poses) is the robot's design: breakfast_cli.body.camera.

    frame = render_rgbd(world.client, pose, seed=7)           # Frame: rgb uint8 HxWx3, depth m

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

from breakfast_cli.body.camera import FETCH_HEAD, MAX_RANGE, MIN_RANGE, CameraPose, Frame, Intrinsics

BASELINE = 0.075  # projector-camera baseline of the structured-light sensor
NEAR, FAR = 0.1, 10.0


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
