"""A head-camera correction: where the camera truly sits in the frame the robot's model gives it.

    X = correction_matrix({"translation_m": [x, y, z], "rotation_xyzw": [qx, qy, qz, qw]})
    eye, forward, up = apply_correction(eye, forward, up, correction)   # the believed camera, corrected
    correction_dict(X) -> the dict above (rounded for storing)
    rotation_angle(R) -> rad

Convention: X is a rigid transform in the camera's OPTICAL frame (x right, y down, z forward),
T_map_camera_true = T_map_camera_model @ X, the form a hand-held-target calibration estimates
(breakfast_cli.robot.calibration).  Pure maths: no PyBullet client is touched here.
"""

from __future__ import annotations

import math

import numpy as np

# the frames' own maths, shared with the world's judge of a calibration (body/frames.py)
from breakfast_cli.body.frames import camera_matrix, optical_rotation, rotation_angle, transform  # noqa: F401


def quat_to_matrix(q) -> np.ndarray:
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def matrix_to_quat(m) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix, w >= 0."""
    m = np.asarray(m, float)
    t = np.trace(m)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = ((m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4)
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 1e-12)) * 2
        v = [0.0, 0.0, 0.0]
        v[i] = s / 4
        v[j] = (m[j, i] + m[i, j]) / s
        v[k] = (m[k, i] + m[i, k]) / s
        q = (v[0], v[1], v[2], (m[k, j] - m[j, k]) / s)
    q = np.asarray(q) / np.linalg.norm(q)
    if q[3] < 0:
        q = -q
    return tuple(float(v) for v in q)


def rotvec_to_matrix(v) -> np.ndarray:
    v = np.asarray(v, float)
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.eye(3)
    k = v / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def correction_matrix(correction: dict) -> np.ndarray:
    return transform(quat_to_matrix(correction["rotation_xyzw"]), np.asarray(correction["translation_m"], float))


def correction_dict(x: np.ndarray) -> dict:
    return {"translation_m": [round(float(v), 7) for v in x[:3, 3]],
            "rotation_xyzw": [round(v, 9) for v in matrix_to_quat(x[:3, :3])]}


def apply_correction(eye, forward, up, correction: dict | None):
    """The camera (eye, forward, up) moved by the correction (unchanged when it is None)."""
    if correction is None:
        return tuple(eye), tuple(forward), tuple(up)
    cam = camera_matrix(eye, forward, up) @ correction_matrix(correction)
    return tuple(cam[:3, 3]), tuple(cam[:3, 2]), tuple(-cam[:3, 1])
