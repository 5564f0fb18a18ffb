"""A camera's frame as a rigid transform: pure maths both sides use.

    camera_matrix(eye, forward, up) -> T_map_optical (4 x 4)   # optical: x right, y down, z forward
    transform(R, t), rotation_angle(R) -> rad

The mind corrects the camera it believes in with these (robot/camera_correction.py); the world
judges a calibration with them (world/calibration_judge.py), each in its own process.
"""

from __future__ import annotations

import math

import numpy as np


def rotation_angle(r) -> float:
    return math.acos(max(-1.0, min(1.0, (float(np.trace(r)) - 1.0) / 2.0)))


def transform(r, t) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def optical_rotation(forward, up) -> np.ndarray:
    """Optical-frame axes (x right, y down, z forward) in the map, from a camera's forward and up."""
    z = np.asarray(forward, float)
    z = z / np.linalg.norm(z)
    y = -np.asarray(up, float)
    y = y - z * (y @ z)
    y = y / np.linalg.norm(y)
    return np.column_stack([np.cross(y, z), y, z])


def camera_matrix(eye, forward, up) -> np.ndarray:
    """T_map_optical (4 x 4) of a camera given as (eye, forward, up)."""
    return transform(optical_rotation(forward, up), np.asarray(eye, float))
