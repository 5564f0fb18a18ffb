"""What a real robot gets wrong about itself, fixed per robot like a serial number.

    flaws = RobotFlaws.from_seed(robot_seed)   # a realistic robot: drawn once from its seed
    flaws = RobotFlaws.none()                  # the ideal robot
    flaws.camera_offset() -> (xyz, quat)       # true camera frame in the believed one

These belong to the physical robot (the world side).  The robot's mind does not know them:
it believes its head camera sits where the URDF says and that its head encoders read true.
They are never re-drawn per outcome; `breakfast calibrate --sim` can estimate the camera part.

Magnitudes (standard deviations of the draw; assumptions of the right order, not measurements
of one robot):
- head-camera extrinsic: 3 mm per axis and 0.3 deg per axis: "millimetres and tenths of a
  degree", the error a factory-mounted head camera carries before a calibration such as the
  PR2's bundle adjustment (Pradeep, Konolige, Berger, ISER 2010) or Fetch's
  robot_calibration package estimates it.
- head pan/tilt encoder offsets: 0.2 deg (about two counts of a 12-bit absolute encoder,
  0.088 deg per count, ROBOTIS Dynamixel MX-64 e-Manual) and gear backlash of 0.33 deg full
  play per joint (the same datasheet: "Backlash 20 arcmin (0.33 deg)").
- base laser's systematic range error: SICK's TiM571 data sheet gives "systematic error
  +-60 mm" beside its 20 mm statistical error (the TiM571-2050101 online data sheet,
  Performance).  Only the bound is stated, so each unit's offset is drawn uniformly within it
  (the GUM's rectangular distribution for a bound and nothing more, JCGM 100:2008 4.3.7) and
  added to every range it returns; the statistical part is the laser's own noise
  (world/laser.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CAMERA_XYZ_SIGMA = 0.003  # m
CAMERA_RPY_SIGMA = math.radians(0.3)
HEAD_OFFSET_SIGMA = math.radians(0.2)
HEAD_BACKLASH = math.radians(0.33)
LASER_SYSTEMATIC = 0.060  # m, the bound of the TiM571's systematic range error


@dataclass(frozen=True)
class RobotFlaws:
    robot_seed: int | None
    camera_xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # in the camera's optical frame (m)
    camera_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)  # rad, about the optical x, y, z
    pan_offset: float = 0.0  # encoder reading minus true angle (rad)
    tilt_offset: float = 0.0
    pan_backlash: float = 0.0  # full play (rad)
    tilt_backlash: float = 0.0
    laser_range_bias: float = 0.0  # m added to every range the base laser returns

    @classmethod
    def none(cls) -> "RobotFlaws":
        return cls(None)

    @classmethod
    def from_seed(cls, robot_seed: int) -> "RobotFlaws":
        # its own stream, apart from every run seed: the same robot whatever it is asked to do
        rng = np.random.default_rng([int(robot_seed), 0x5E121A1])
        xyz = rng.normal(0.0, CAMERA_XYZ_SIGMA, 3)
        rpy = rng.normal(0.0, CAMERA_RPY_SIGMA, 3)
        pan, tilt = rng.normal(0.0, HEAD_OFFSET_SIGMA, 2)
        bias = rng.uniform(-LASER_SYSTEMATIC, LASER_SYSTEMATIC)  # drawn last: the draws above stay as they were
        return cls(int(robot_seed), tuple(float(v) for v in xyz), tuple(float(v) for v in rpy),
                   float(pan), float(tilt), HEAD_BACKLASH, HEAD_BACKLASH, float(bias))

    @property
    def ideal(self) -> bool:
        return self.robot_seed is None

    def camera_rotation(self) -> np.ndarray:
        """Rotation of the true optical frame in the believed optical frame."""
        r, p, y = self.camera_rpy
        cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        return rz @ ry @ rx

    def as_dict(self) -> dict:
        return {"robot_seed": self.robot_seed, "camera_xyz_m": [round(v, 5) for v in self.camera_xyz],
                "camera_rpy_deg": [round(math.degrees(v), 4) for v in self.camera_rpy],
                "head_offsets_deg": [round(math.degrees(self.pan_offset), 4), round(math.degrees(self.tilt_offset), 4)],
                "head_backlash_deg": [round(math.degrees(self.pan_backlash), 4),
                                      round(math.degrees(self.tilt_backlash), 4)],
                "laser_range_bias_m": round(self.laser_range_bias, 5)}
