"""`breakfast calibrate --sim`: a realistic robot calibrates its head camera in the household.

    report = run_calibration(scene, catalog, robot_seed=0, seed=0, poses=8)
    report.result                     # the robot's CalibrationResult (breakfast_cli.robot.calibration)
    report.before, report.after       # {"position_mm", "angle_deg", ...}: the believed camera's
                                      # error at TEST_HEAD_POSES without and with the correction

The world runs in a driver process of its own (breakfast_cli.sessions.world_process); this
process is the mind's and holds none of it.  The robot's procedure gets its port and nothing
else; only after it has finished does it turn its head to a few test poses and stamp each
moment, with the camera it believes in there (its model's, and corrected); the world judges
those against the true camera at the stamps (breakfast_cli.world.calibration_judge: each
relative to its base, believed in believed, true in true, so the figures are the mount's
error alone, not the localiser's) and sends back only the judgement.  Nothing of it goes to
the robot's procedure.  ``scene`` None: the world loads ``scene_path`` (None: the shipped
household), and this process never holds the scene.
"""

from __future__ import annotations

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


def judging_moments(mind, correction: dict):
    """The mind's side of the judgement: at each of TEST_HEAD_POSES, a stamp and the camera it
    believes in there (its model's and corrected), in its believed base."""
    from breakfast_cli.robot.camera_correction import apply_correction

    moments = []
    for k, (pan, tilt) in enumerate(TEST_HEAD_POSES):
        mind.point_head(pan, tilt)
        mind.step(SETTLE_S)
        tag = f"calibration-test-{k}"
        mind.hw.stamp(tag)
        nominal = mind.nominal_camera_pose()
        moments.append((tag, nominal, apply_correction(*nominal, correction), mind.base_pose()))
    return moments


def run_calibration(scene, catalog, robot_seed: int = 0, seed: int = 0, poses: int = 8,
                    scene_path=None, site=None) -> CalibrationReport:
    """Build the household (seeded) in its own process, let the realistic robot `robot_seed`
    calibrate, have the world judge it."""
    from breakfast_cli.robot.calibration import calibrate
    from breakfast_cli.sessions.world_process import robot_apart

    with robot_apart("realistic", seed=seed, robot_seed=robot_seed, scene=scene, scene_path=scene_path,
                     catalog=catalog, site=site, keep_awake=True) as (wp, _site, mind):
        t0 = mind.sim_time
        result = calibrate(mind, poses=poses, rng=np.random.default_rng([seed, 0xCA1]))
        sim_seconds = mind.sim_time - t0
        judged = wp.judge_camera(judging_moments(mind, result.correction))
    return CalibrationReport(robot_seed, result, judged["before"], judged["after"], sim_seconds)
