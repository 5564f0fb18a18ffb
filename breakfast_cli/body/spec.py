"""The Fetch-like robot as data: its URDF, joint names, postures and motor limits.

Shared by the physical body in the world (breakfast_cli.world.body) and by the robot's own
kinematic model (breakfast_cli.robot.model): a robot knows its own design.

Geometry (sim_scenes/robot/fetch_like.urdf): base radius 0.26 m; torso, head pan/tilt and
camera offsets as Fetch's URDF; shoulder 0.12 m ahead of the base centre at 0.726 m + torso;
upper arm 0.36 m, forearm 0.34 m, wrist to TCP 0.245 m; top-down reach 0.55-0.85 m ahead
of the base centre at table height with the torso at 0.30 m.
"""

from __future__ import annotations

from breakfast_cli.house.resources import SCENES_DIR

URDF = SCENES_DIR / "robot" / "fetch_like.urdf"
ARM_JOINTS = ("shoulder_pan", "shoulder_lift", "upperarm_roll", "elbow_flex", "forearm_roll", "wrist_flex",
              "wrist_roll")
BASE_JOINTS = ("base_x", "base_y", "base_theta")
HEAD_JOINTS = ("head_pan", "head_tilt")
FINGERS = ("l_finger", "r_finger")
GRIPPER_MAX = 0.055  # half opening (m): fingers 11 cm apart when open
GRIP_FORCE = 40.0  # N per finger (Fetch's gripper: about 60 N)
FINGER_FRICTION = 1.2
# Driving and carrying posture: the hand beside the robot's left shoulder, pointing down, the
# TCP ~0.5 m left of the base centre and ~1.05 m up (torso at WORK_TORSO), so a held object
# hangs above table height and outside the camera's view.
SIDE = (1.55, -1.42, 0.0, 1.69, 0.0, 1.31, 0.0)
TUCK = SIDE
CARRY = SIDE
WORK_TORSO = 0.30
IK_REST = (0.0, -0.5, 0.0, 1.6, 0.0, 1.0, 0.0)  # preferred elbow-up reaching posture (IK null space)
ARM_FORCES = (120.0, 120.0, 80.0, 80.0, 60.0, 40.0, 40.0)
ARM_MAX_VEL = (1.25, 1.45, 1.57, 1.5, 1.57, 2.2, 2.2)
BASE_RADIUS = 0.26

# The calibration target: a printed checkerboard card on the back of the gripper
# (calibration_plate_link, sim_scenes/robot/fetch_like.urdf), as Fetch's robot_calibration
# package observes a target held up by the arm.  It is VISUAL ONLY (no collision shape: grasps
# and collision checks do not know it is there).  The robot knows its design: 5 x 8 squares of
# 13 mm on an 8 x 12 cm card, the card's frame at its printed centre, z out of the print.
BOARD_LINK = "calibration_plate_link"
BOARD_CARD = (0.08, 0.12)  # card size along the link's x and y (m)
BOARD_SQUARES = (5, 8)  # squares along x and y; the inner corners are a 4 x 7 grid
BOARD_SQUARE = 0.013  # m


def board_corners():
    """The inner corners in the card's frame, (4 * 7) x 3, x-major (corner (i, j) at i * 7 + j)."""
    nx, ny = BOARD_SQUARES[0] - 1, BOARD_SQUARES[1] - 1
    return [((i - (nx - 1) / 2) * BOARD_SQUARE, (j - (ny - 1) / 2) * BOARD_SQUARE, 0.0)
            for i in range(nx) for j in range(ny)]
