"""The world's judgement of a head-camera calibration: the camera the robot believes in against
the true one, at moments the robot stamped.

    errors = judge_camera(log, [(tag, nominal, corrected, believed_base), ...])
    errors -> {"before": {"position_mm", "angle_deg", "position_mm_max", "angle_deg_max"}, "after": {...}}

Each camera is taken relative to its base (the believed camera in the believed base, the true
camera in the true base), so the figures are the mount's error alone, not the localiser's.
The truth (the log's stamp) stays here; only the judgement goes back.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.body.frames import camera_matrix, rotation_angle, transform


def _in_base(cam: np.ndarray, base) -> np.ndarray:
    c, s = math.cos(base[2]), math.sin(base[2])
    b = transform(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), (base[0], base[1], 0.0))
    return np.linalg.inv(b) @ cam


def camera_error(believed, believed_base, true, true_base) -> tuple[float, float]:
    """(position m, angle rad) between a believed and the true camera, each in its base's frame."""
    b = _in_base(camera_matrix(*believed), believed_base)
    t = _in_base(camera_matrix(*true), true_base)
    return float(np.linalg.norm(b[:3, 3] - t[:3, 3])), rotation_angle(b[:3, :3].T @ t[:3, :3])


def summary(errors) -> dict:
    pos = [e[0] * 1000 for e in errors]
    ang = [math.degrees(e[1]) for e in errors]
    return {"position_mm": round(float(np.mean(pos)), 3), "angle_deg": round(float(np.mean(ang)), 4),
            "position_mm_max": round(float(max(pos)), 3), "angle_deg_max": round(float(max(ang)), 4)}


def judge_camera(log, moments) -> dict:
    """``moments``: (stamp tag, the model's camera, the corrected camera, the believed base) each."""
    before, after = [], []
    for tag, nominal, corrected, base in moments:
        truth = log[tag]
        before.append(camera_error(nominal, base, truth["camera"], truth["base"]))
        after.append(camera_error(corrected, base, truth["camera"], truth["base"]))
    return {"before": summary(before), "after": summary(after)}
