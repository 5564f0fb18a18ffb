"""`breakfast calibrate --sim`: a realistic robot calibrates its head camera in the household.

    report = run_calibration(scene, catalog, robot_seed=0, seed=0, poses=8)
    report.result                     # the robot's CalibrationResult (breakfast_cli.robot.calibration)
    report.before, report.after       # {"position_mm", "angle_deg", ...}: the believed camera's
                                      # error at TEST_HEAD_POSES without and with the correction

Like breakfast_cli.sessions.episode this holds both sides.  The robot's procedure gets its Hardware
and nothing else; only after it has finished does the world compare the camera the robot
believes in (its model's, then corrected) with the true one (breakfast_cli.world.body) at a
few head poses.  Both are taken relative to the base (believed camera in the believed base,
true camera in the true base), so the figures are the mount's error alone, not the
localiser's.  Nothing of this judgement goes back to the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# head (pan, tilt) poses at which the camera's error is judged: looking at table height left,
# ahead and right, near and far, visited in this order (so the head arrives from both sides)
TEST_HEAD_POSES = ((0.0, 0.45), (-0.5, 0.7), (0.5, 0.7), (0.5, 0.3), (-0.5, 0.3), (0.0, 0.8))
SETTLE_S = 0.4


@dataclass
class CalibrationReport:
    robot_seed: int
    result: object  # robot.calibration.CalibrationResult
    before: dict
    after: dict
    sim_seconds: float


def _in_base(cam: np.ndarray, base) -> np.ndarray:
    from breakfast_cli.robot.camera_correction import transform

    c, s = math.cos(base[2]), math.sin(base[2])
    b = transform(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), (base[0], base[1], 0.0))
    return np.linalg.inv(b) @ cam


def camera_error(believed, believed_base, true, true_base) -> tuple[float, float]:
    """(position m, angle rad) between a believed and the true camera, each in its base's frame."""
    from breakfast_cli.robot.camera_correction import camera_matrix, rotation_angle

    b = _in_base(camera_matrix(*believed), believed_base)
    t = _in_base(camera_matrix(*true), true_base)
    return float(np.linalg.norm(b[:3, 3] - t[:3, 3])), rotation_angle(b[:3, :3].T @ t[:3, :3])


def _summary(errors) -> dict:
    pos = [e[0] * 1000 for e in errors]
    ang = [math.degrees(e[1]) for e in errors]
    return {"position_mm": round(float(np.mean(pos)), 3), "angle_deg": round(float(np.mean(ang)), 4),
            "position_mm_max": round(float(max(pos)), 3), "angle_deg_max": round(float(max(ang)), 4)}


def judge(body, mind, correction: dict) -> tuple[dict, dict]:
    """World side, after the procedure: the believed camera's error before and after, at TEST_HEAD_POSES."""
    from breakfast_cli.robot.camera_correction import apply_correction

    before, after = [], []
    for pan, tilt in TEST_HEAD_POSES:
        mind.point_head(pan, tilt)
        mind.step(SETTLE_S)
        nominal = mind.nominal_camera_pose()
        believed_base, true_base = mind.base_pose(), body.true_base_pose()
        true = body.true_camera_pose()
        before.append(camera_error(nominal, believed_base, true, true_base))
        after.append(camera_error(apply_correction(*nominal, correction), believed_base, true, true_base))
    return _summary(before), _summary(after)


def run_calibration(scene, catalog, robot_seed: int = 0, seed: int = 0, poses: int = 8) -> CalibrationReport:
    """Build the household (seeded), let the realistic robot `robot_seed` calibrate, judge it."""
    from breakfast_cli.robot.calibration import calibrate
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    with open_world(scene, catalog, seed=seed) as world:
        world.keep_awake()
        with robot_in(world, "realistic", seed=seed, robot_seed=robot_seed) as (body, _hw, _log, mind):
            t0 = mind.sim_time
            result = calibrate(mind, poses=poses, rng=np.random.default_rng([seed, 0xCA1]))
            sim_seconds = mind.sim_time - t0
            before, after = judge(body, mind, result.correction)
    return CalibrationReport(robot_seed, result, before, after, sim_seconds)
