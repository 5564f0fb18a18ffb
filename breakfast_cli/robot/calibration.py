"""The robot calibrates its own head camera from the checkerboard card on its gripper.

    result = calibrate(robot, poses=8, rng=np.random.default_rng(0))
    result.correction      # {"translation_m", "rotation_xyzw"}: Robot(..., camera_correction=...)
    result.views           # per pose: was the card found, its reprojection error
    result.corners_found   # how many poses showed all the card's inner corners
    result.residuals       # reprojection RMS (px) before/after, spread of the per-pose estimates

A hand-held-target calibration, as Fetch's robot_calibration package or the PR2's
(Pradeep, Konolige, Berger, ISER 2010) do it, with the robot's own senses only (a Hardware's
frames and encoders and the robot's self-model; never the world):

  1. hold the card (breakfast_cli.body.spec BOARD_*) up at `poses` places in front of the head,
     each chosen on the self-model: reachable by IK, collision-free, the card facing the camera
     and not hidden behind the arm (rays cast in the model's own client);
  2. point the head at the card, always arriving from the same side (its gears' play is then
     the same for every pose), let the arm come to rest, take a frame;
  3. find the 4 x 7 inner corners (cv2.findChessboardCorners, cv2.cornerSubPix), ordered by
     where the model predicts them (a checkerboard looks the same turned half a turn);
  4. cv2.solvePnP with the head camera's intrinsics: the card in the frame of the camera as it
     truly is; forward kinematics of the model (the arm's encoders read true): the card in the
     map frame, and the camera where the URDF mounts it on the head's encoder angles;
  5. X in closed form per pose, X_i = T_cam_model^-1 T_card T_cam_card^-1, averaged (rotation:
     the SVD projection of the summed rotations; translation: the mean), then refined by
     Gauss-Newton on every corner's reprojection error over all poses.

X is a rigid transform in the optical frame (breakfast_cli.robot.camera_correction).  Card and
camera both hang off the same base estimate, so the result does not depend on where the
robot believes it stands.  What a fixed X cannot hold: the head's gear backlash (the head
stops half a play short on the side it came from: X holds the side the calibration came
from, so a later look arriving from the other side is off by the play) and the part of a
pan-encoder offset that changes with tilt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.robot.camera_correction import (camera_matrix, correction_dict, matrix_to_quat, quat_to_matrix,
                                                   rotation_angle, rotvec_to_matrix, transform)
from breakfast_cli.body.spec import BOARD_CARD, BOARD_LINK, BOARD_SQUARES, TUCK, board_corners
from breakfast_cli.robot.grasping import PlanningScene, arm_collision_fn, plan_arm, retreat

PATTERN = (BOARD_SQUARES[1] - 1, BOARD_SQUARES[0] - 1)  # OpenCV's (per row, rows): rows run along y
MIN_VIEWS = 3  # fewer poses with the card found and there is nothing to average
CANDIDATES_PER_POSE = 6  # card placements tried per wanted pose before giving up
DISTANCE = (0.35, 0.75)  # camera to card (m): a 13 mm square spans 10-21 px; near and far tell
#                          a sideways shift of the camera from a turn
AZIMUTH = 0.45  # rad either side of straight ahead of the head's pan axis
ELEVATION = (0.30, 0.75)  # rad below the horizontal
CARD_TILT = 0.35  # rad: the card is turned up to this far from facing the camera
SETTLE_S = 0.6  # the arm and head come to rest before the frame
TIME_STEP = 1.0 / 120.0  # as the executor works
HEAD_APPROACH = 0.03  # rad overshoot before each head pose: several times any gear play (0.33 deg)
OUTLIER_PX = 1.5  # a pose whose corners miss by more than this (RMS) after the fit is dropped


class CalibrationError(RuntimeError):
    """The procedure could not see the card often enough to estimate anything."""


@dataclass
class View:
    head: tuple[float, float]  # head pan, tilt encoders when the frame was taken
    found: bool
    rms_px: float | None = None  # reprojection RMS under the final correction
    used: bool = False
    # the observation (not reported)
    corners: np.ndarray | None = None
    cam_model: np.ndarray | None = None  # T_map_optical as the model mounts the camera
    card: np.ndarray | None = None  # T_map_card by forward kinematics

    def to_json(self) -> dict:
        return {"head": [round(v, 4) for v in self.head], "found": self.found, "used": self.used,
                "rms_px": None if self.rms_px is None else round(self.rms_px, 3)}


@dataclass
class CalibrationResult:
    correction: dict
    poses: int
    views: list[View] = field(default_factory=list)
    residuals: dict = field(default_factory=dict)

    @property
    def corners_found(self) -> int:
        return sum(1 for v in self.views if v.found)


# -- geometry -------------------------------------------------------------------------------
def _pose_matrix(pos, quat) -> np.ndarray:
    return transform(quat_to_matrix(quat), np.asarray(pos, float))


def _project(k: np.ndarray, pts_cam: np.ndarray) -> np.ndarray:
    z = pts_cam[:, 2:3]
    return (pts_cam[:, :2] / z) * np.array([k[0, 0], k[1, 1]]) + np.array([k[0, 2], k[1, 2]])


def _corners_h() -> np.ndarray:
    pts = np.asarray(board_corners(), float)
    return np.hstack([pts, np.ones((len(pts), 1))])


def _predict(view_cam: np.ndarray, card: np.ndarray, x: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Pixels of the card's corners for a camera at view_cam @ x."""
    pts = (np.linalg.inv(view_cam @ x) @ card @ _corners_h().T).T[:, :3]
    return _project(k, pts)


def _mean_rotation(rs) -> np.ndarray:
    u, _, vt = np.linalg.svd(np.sum(rs, axis=0))
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def _order_corners(found: np.ndarray, predicted: np.ndarray) -> np.ndarray:
    """The detected corners in board_corners() order: of the grid's four symmetric readings,
    the one nearest to where the model predicts the corners."""
    nx, ny = BOARD_SQUARES[0] - 1, BOARD_SQUARES[1] - 1
    grid = found.reshape(nx, ny, 2)  # OpenCV's rows (4) of corners along y (7)
    best, best_err = None, math.inf
    for flip_i in (False, True):
        for flip_j in (False, True):
            g = grid[::-1] if flip_i else grid
            g = g[:, ::-1] if flip_j else g
            cand = g.reshape(-1, 2)
            err = float(np.mean(np.linalg.norm(cand - predicted, axis=1)))
            if err < best_err:
                best, best_err = cand, err
    return best


def find_corners(rgb: np.ndarray) -> np.ndarray | None:
    """The card's inner corners (N x 2, sub-pixel) in an RGB frame, or None."""
    import cv2

    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    ok, corners = cv2.findChessboardCorners(gray, PATTERN, flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                            | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not ok:
        return None
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 50, 0.005)
    corners = cv2.cornerSubPix(gray, corners, (4, 4), (-1, -1), criteria)
    return corners.reshape(-1, 2).astype(np.float64)


def _pnp(corners: np.ndarray, k: np.ndarray, guess: np.ndarray) -> np.ndarray:
    """T_camera_card from the corners, started from the model's prediction."""
    import cv2

    rvec, _ = cv2.Rodrigues(guess[:3, :3])
    tvec = guess[:3, 3].reshape(3, 1).copy()
    ok, rvec, tvec = cv2.solvePnP(np.asarray(board_corners(), float), corners, k, None, rvec, tvec,
                                  useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
    r, _ = cv2.Rodrigues(rvec)
    return transform(r, tvec.ravel())


# -- the solve ----------------------------------------------------------------------------------
def _residuals(views, x, k) -> np.ndarray:
    return np.concatenate([(_predict(v.cam_model, v.card, x, k) - v.corners).ravel() for v in views])


def _refine(views, x0, k, iterations: int = 10) -> np.ndarray:
    """Gauss-Newton on the reprojection errors, X = X0 @ exp([dr, dt]) (numerical Jacobian)."""
    x = x0.copy()

    def moved(d):
        return x @ transform(rotvec_to_matrix(d[:3]), d[3:])

    for _ in range(iterations):
        r0 = _residuals(views, x, k)
        jac = np.empty((len(r0), 6))
        for i, h in enumerate((1e-5,) * 3 + (1e-5,) * 3):
            d = np.zeros(6)
            d[i] = h
            jac[:, i] = (_residuals(views, moved(d), k) - _residuals(views, moved(-d), k)) / (2 * h)
        step, *_ = np.linalg.lstsq(jac, -r0, rcond=None)
        x = moved(step)
        if np.linalg.norm(step[:3]) < 1e-8 and np.linalg.norm(step[3:]) < 1e-8:
            break
    return x


def solve_correction(views, k: np.ndarray):
    """(X, residuals) from the views whose corners were found."""
    views = [v for v in views if v.found]
    per_view = []
    for v in views:
        guess = np.linalg.inv(v.cam_model) @ v.card
        cam_card = _pnp(v.corners, k, guess)
        per_view.append(np.linalg.inv(v.cam_model) @ v.card @ np.linalg.inv(cam_card))
    x0 = transform(_mean_rotation([m[:3, :3] for m in per_view]), np.mean([m[:3, 3] for m in per_view], axis=0))
    used = list(range(len(views)))
    x = _refine(views, x0, k)
    rms = [float(np.sqrt(np.mean(_residuals([v], x, k) ** 2))) for v in views]
    keep = [i for i, e in enumerate(rms) if e <= max(OUTLIER_PX, 3 * float(np.median(rms)))]
    if len(keep) < len(views) and len(keep) >= MIN_VIEWS:
        used = keep
        x = _refine([views[i] for i in used], x, k)
        rms = [float(np.sqrt(np.mean(_residuals([v], x, k) ** 2))) for v in views]
    for i, v in enumerate(views):
        v.rms_px, v.used = rms[i], i in used
    chosen = [views[i] for i in used]
    spread_t = [np.linalg.norm(per_view[i][:3, 3] - x[:3, 3]) for i in used]
    spread_r = [rotation_angle(per_view[i][:3, :3].T @ x[:3, :3]) for i in used]
    residuals = {
        "views_used": len(chosen),
        "reprojection_px_before": round(float(np.sqrt(np.mean(_residuals(chosen, np.eye(4), k) ** 2))), 3),
        "reprojection_px_after": round(float(np.sqrt(np.mean(_residuals(chosen, x, k) ** 2))), 3),
        "pose_spread_mm": round(1000 * float(np.sqrt(np.mean(np.square(spread_t)))), 3),
        "pose_spread_deg": round(math.degrees(float(np.sqrt(np.mean(np.square(spread_r))))), 4),
    }
    return x, residuals


# -- the procedure on the robot ------------------------------------------------------------------
def _card_targets(robot, rng, n: int):
    """Card poses (4 x 4, map frame) in front of the head camera, seeded."""
    eye, _, _ = robot.nominal_camera_pose()
    yaw = robot.base_pose()[2]
    out = []
    for _ in range(n):
        dist = rng.uniform(*DISTANCE)
        az = yaw + rng.uniform(-AZIMUTH, AZIMUTH)
        el = rng.uniform(*ELEVATION)
        d = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), -math.sin(el)])
        centre = np.asarray(eye) + dist * d
        # the print faces the camera, then is nodded (about the horizontal axis across the line
        # of sight) and turned (about the vertical) by up to CARD_TILT each
        across = np.cross(d, [0.0, 0.0, 1.0])
        across /= np.linalg.norm(across)
        nod = rotvec_to_matrix(across * rng.uniform(-CARD_TILT, CARD_TILT))
        turn = rotvec_to_matrix([0.0, 0.0, rng.uniform(-CARD_TILT, CARD_TILT)])
        normal = turn @ nod @ -d
        side = np.cross([0.0, 0.0, 1.0], normal)
        side /= np.linalg.norm(side)
        up = np.cross(normal, side)
        roll = rng.uniform(-math.pi, math.pi)  # and spun in its own plane
        cx = math.cos(roll) * side + math.sin(roll) * up
        out.append(transform(np.column_stack([cx, np.cross(normal, cx), normal]), centre))
    return out


def _card_visible(robot, card: np.ndarray) -> bool:
    """In the self-model (arm and head already set): the print faces the camera and no part of
    the robot or the map lies on the rays from the camera to its corners."""
    import pybullet as p

    eye, fwd, _ = robot.nominal_camera_pose()
    eye = np.asarray(eye)
    to_eye = eye - card[:3, 3]
    if card[:3, 2] @ to_eye / np.linalg.norm(to_eye) < math.cos(math.radians(55)):
        return False
    hx, hy = BOARD_CARD[0] / 2, BOARD_CARD[1] / 2
    pts = [card[:3, :3] @ np.array([sx * hx, sy * hy, 0.0]) + card[:3, 3] for sx in (-1, 1) for sy in (-1, 1)]
    pts.append(card[:3, 3])
    froms, tos = [], []
    for q in pts:
        d = (q - eye) / np.linalg.norm(q - eye)
        froms.append((eye + 0.08 * d).tolist())  # from outside the head's own shell
        tos.append((q - 0.004 * d).tolist())  # to just short of the print (the gripper is behind it)
    hits = p.rayTestBatch(froms, tos, physicsClientId=robot.client)
    return all(h[0] == -1 for h in hits)


def _plan_pose(robot, ps, card: np.ndarray, card_in_tcp: np.ndarray, rng):
    """(arm conf, head pan, tilt) holding the card at `card`, or None."""
    tcp = card @ np.linalg.inv(card_in_tcp)
    collides = arm_collision_fn(robot, ps)
    with robot.saved_state():
        for k in range(3):
            q = robot.ik(tuple(tcp[:3, 3]), matrix_to_quat(tcp[:3, :3]), seeds=3, rng=rng, from_rest=(k == 0))
            if q is None or collides(q):
                continue
            robot.set_arm_conf(q)
            pan, tilt = robot.model.head_angles_for(card[:3, 3])
            robot.model.sync(robot.base_pose(), {"head_pan": pan, "head_tilt": tilt})
            if _card_visible(robot, card):
                return q, (pan, tilt)
    return None


def _point_head_from_one_side(robot, pan: float, tilt: float) -> None:
    """Overshoot, then come to the target from below on both joints: geared joints settle on
    the same side of their play every time, so the play is one constant offset for all poses
    (the usual anti-backlash approach of measuring machines) instead of a +-half-play scatter."""
    robot.point_head(pan - HEAD_APPROACH, tilt - HEAD_APPROACH)
    robot.point_head(pan, tilt)


def calibrate(robot, poses: int = 8, rng=None, on_view=None) -> CalibrationResult:
    """Run the procedure (the robot stands where it is); the arm is tucked again after."""
    from breakfast_cli.body.camera import FETCH_HEAD

    rng = rng if rng is not None else np.random.default_rng(0)
    k = FETCH_HEAD.K  # the head camera's intrinsics (the robot's own datasheet)
    dt0 = robot.dt
    robot.set_time_step(TIME_STEP)
    ps = PlanningScene(robot.client, robot.model.static)
    views: list[View] = []
    try:
        card_in_tcp = np.linalg.inv(_pose_matrix(*robot.tcp_pose())) @ _pose_matrix(*robot.link_pose(BOARD_LINK))
        targets = _card_targets(robot, rng, poses * CANDIDATES_PER_POSE)
        for card in targets:
            if len(views) >= poses:
                break
            plan = _plan_pose(robot, ps, card, card_in_tcp, rng)
            if plan is None:
                continue
            q, head = plan
            path = plan_arm(robot, q, arm_collision_fn(robot, ps), rng)
            if path is None or not robot.move_arm(path, speed=0.8):
                continue
            _point_head_from_one_side(robot, *robot.head_angles_for(robot.link_pose(BOARD_LINK)[0]))
            robot.step(SETTLE_S)
            frame = robot.hw.camera_frame()  # pixels only: the frame carries no pose
            cam = camera_matrix(*robot.nominal_camera_pose())
            card_fk = _pose_matrix(*robot.link_pose(BOARD_LINK))
            head = (robot.encoder("head_pan"), robot.encoder("head_tilt"))
            corners = find_corners(frame.rgb)
            view = View(head, corners is not None)
            if corners is not None:
                view.corners = _order_corners(corners, _predict(cam, card_fk, np.eye(4), k))
                view.cam_model, view.card = cam, card_fk
            views.append(view)
            if on_view is not None:
                on_view(view)
        retreat(robot, ps, rng, posture=TUCK)
    finally:
        robot.set_time_step(dt0)
    found = [v for v in views if v.found]
    if len(found) < MIN_VIEWS:
        raise CalibrationError(f"the card was seen in {len(found)} of {len(views)} poses "
                               f"(at least {MIN_VIEWS} are needed)")
    x, residuals = solve_correction(views, k)
    return CalibrationResult(correction_dict(x), poses, views, residuals)

