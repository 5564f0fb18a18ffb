"""Head-camera calibration (issue: the realistic robot, part 2): the card, the solve, the store, the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import snapshot

import pybullet as pb  # noqa: E402
import cv2  # noqa: E402,F401


def _synthetic_views(x_true, n=6, noise_px=0.0, seed=0):
    """Views of the card as a camera at T_model @ x_true would see them (no renderer)."""
    from breakfast_cli.body.camera import FETCH_HEAD
    from breakfast_cli.robot.calibration import View, _predict
    from breakfast_cli.robot.camera_correction import rotvec_to_matrix, transform

    rng = np.random.default_rng(seed)
    views = []
    for _ in range(n):
        cam = transform(rotvec_to_matrix(rng.normal(0, 0.5, 3)), rng.normal(0, 0.3, 3))
        dist = rng.uniform(0.35, 0.75)
        card_in_cam = transform(rotvec_to_matrix([math.pi + rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3),
                                                  rng.uniform(-3, 3)]), [rng.uniform(-0.05, 0.05),
                                                                         rng.uniform(-0.05, 0.05), dist])
        card = cam @ card_in_cam
        uv = _predict(cam, card, x_true, FETCH_HEAD.K) + rng.normal(0, noise_px, (28, 2))
        views.append(View((0.0, 0.0), True, corners=uv, cam_model=cam, card=card))
    return views


def test_the_solve_recovers_a_known_correction():
    from breakfast_cli.body.camera import FETCH_HEAD
    from breakfast_cli.robot.calibration import solve_correction
    from breakfast_cli.robot.camera_correction import rotation_angle, rotvec_to_matrix, transform

    x_true = transform(rotvec_to_matrix(np.radians([0.3, -0.4, 0.6])), [0.004, -0.003, 0.005])
    x, res = solve_correction(_synthetic_views(x_true), FETCH_HEAD.K)
    assert np.linalg.norm(x[:3, 3] - x_true[:3, 3]) < 1e-6
    assert rotation_angle(x[:3, :3].T @ x_true[:3, :3]) < 1e-6
    assert res["reprojection_px_after"] < 1e-3 < res["reprojection_px_before"]
    # with 0.2 px of corner noise it still lands within a millimetre
    x, _ = solve_correction(_synthetic_views(x_true, n=8, noise_px=0.2, seed=1), FETCH_HEAD.K)
    assert np.linalg.norm(x[:3, 3] - x_true[:3, 3]) < 1e-3


def test_correction_round_trip_and_apply():
    from breakfast_cli.robot.camera_correction import apply_correction, correction_dict, correction_matrix
    from breakfast_cli.robot.camera_correction import rotvec_to_matrix, transform

    x = transform(rotvec_to_matrix([0.01, -0.02, 0.005]), [0.003, 0.001, -0.002])
    assert np.allclose(correction_matrix(correction_dict(x)), x, atol=1e-6)
    eye, fwd, up = (0.1, 0.2, 1.3), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)
    assert apply_correction(eye, fwd, up, None) == (eye, fwd, up)
    e2, f2, u2 = apply_correction(eye, fwd, up, correction_dict(x))
    # optical x = -y(map), y = -z(map), z = +x(map) for this camera
    assert np.allclose(np.subtract(e2, eye), [-0.002, -0.003, -0.001], atol=1e-6)
    assert abs(np.linalg.norm(f2) - 1) < 1e-9 and abs(np.dot(f2, u2)) < 1e-9


def test_the_card_is_visual_only():
    from breakfast_cli.base.pb_client import connect_direct
    from breakfast_cli.body.spec import BOARD_LINK, URDF

    c = connect_direct()
    try:
        body = pb.loadURDF(str(URDF), physicsClientId=c)
        link = next(j for j in range(pb.getNumJoints(body, physicsClientId=c))
                    if pb.getJointInfo(body, j, physicsClientId=c)[12].decode() == BOARD_LINK)
        assert pb.getCollisionShapeData(body, link, physicsClientId=c) == ()
        assert len([v for v in pb.getVisualShapeData(body, physicsClientId=c) if v[1] == link]) == 2
    finally:
        pb.disconnect(physicsClientId=c)


@pytest.mark.slow
def test_calibration_reduces_the_camera_error():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.calibration import run_calibration
    from breakfast_cli.world.flaws import RobotFlaws

    catalog = load_catalog()
    report = run_calibration(load_scene(catalog=catalog), catalog, robot_seed=0, seed=0, poses=6)
    res = report.result
    assert res.corners_found >= 5 and res.residuals["views_used"] >= 5
    assert res.residuals["reprojection_px_after"] < 0.5 < res.residuals["reprojection_px_before"]
    assert report.before["position_mm"] > 2.0  # the robot's flaws are real ...
    assert report.after["position_mm"] < report.before["position_mm"] / 3  # ... and mostly gone
    assert report.after["angle_deg"] < report.before["angle_deg"] / 2
    # the estimate is close to the mount error drawn for this robot (which the robot never saw)
    flaws = RobotFlaws.from_seed(0)
    assert np.linalg.norm(np.subtract(res.correction["translation_m"], flaws.camera_xyz)) < 0.002


@pytest.mark.slow
def test_calibrate_cli_then_serve_uses_it(run, home):
    run("teach", "milk-only", "--items", "milk")
    first = run.json("serve", "milk-only", "--sim", "--seed", "3")
    assert first["robot"]["calibrated"] is False
    doc = run.json("calibrate", "--sim", "--robot-seed", "0", "--poses", "6")
    assert set(doc) >= {"robot_seed", "poses", "corners_found", "before", "after", "stored"}
    assert doc["robot_seed"] == 0 and doc["poses"] == 6 and doc["corners_found"] >= 5
    for k in ("before", "after"):
        assert set(doc[k]) >= {"position_mm", "angle_deg"}
    assert doc["after"]["position_mm"] < doc["before"]["position_mm"] / 3
    assert (home / "calibration.yaml").is_file() and doc["stored"].endswith("calibration.yaml")
    second = run.json("serve", "milk-only", "--sim", "--seed", "3")
    assert second["robot"]["calibrated"] is True
    # the mount's share of the camera error drops; the map-frame camera_error_m also carries the
    # localisation error, so it is not asserted to drop (see docs/robot.md, Calibration)
    assert second["robot"]["camera_mount_error_m"] < first["robot"]["camera_mount_error_m"] / 2


GOOD = ("schema_version: 1\nrobot_seed: 4\ncamera_correction: {translation_m: [0.001, 0.0, 0.0], "
        "rotation_xyzw: [0.0, 0.0, 0.0, 1.0]}\n")


@pytest.mark.parametrize("text, message", [
    (GOOD, "calibration of robot seed 4, not of --robot-seed 0"),
    ("robot_seed: [1\n", "not valid YAML"),
    ("robot_seed: 0\n", "camera_correction needs"),
    (GOOD.replace("robot_seed: 4", "robot_seed: 0").replace("1.0]", "2.0]"), "not a unit quaternion"),
    (GOOD.replace("robot_seed: 4", "robot_seed: 0").replace("0.001", "0.5"), "more than 0.1 m"),
    (GOOD.replace("robot_seed: 4", "robot_seed: yes"), "robot_seed must be an integer"),
])
def test_bad_calibration_file_stops_a_sim_run(run, taught, text, message):
    (taught / "calibration.yaml").write_text(text)
    before = snapshot(taught)
    err = run("serve", "milk-in-a-cup", "--sim", "--seed", "3", code=2).stderr
    assert message in err and len(err.strip().splitlines()) == 1
    assert snapshot(taught) == before
    # runs that do not use the realistic robot are not stopped by it
    run("serve", "milk-in-a-cup")


def test_matching_calibration_file_is_accepted(run, taught):
    from breakfast_cli.memory.calibration_file import load_correction
    from breakfast_cli.memory.store import Store

    (taught / "calibration.yaml").write_text(GOOD)
    assert load_correction(Store(taught), 4)["translation_m"] == [0.001, 0.0, 0.0]


@pytest.mark.parametrize("args, message", [
    (["calibrate"], "needs --sim"),
    (["calibrate", "--sim", "--poses", "2"], "--poses must be from 3"),
    (["calibrate", "--sim", "--robot-seed", "-1"], "--robot-seed must be"),
    (["calibrate", "--sim", "--household", "attic"], "unknown household"),
])
def test_calibrate_bad_input(run, taught, args, message):
    before = snapshot(taught)
    assert message in run(*args, code=2).stderr
    assert snapshot(taught) == before


def test_calibrate_into_an_unwritable_home_fails_before_running(run, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert "not a directory" in run("--home", str(blocker), "calibrate", "--sim", code=2).stderr
