"""Sensor specifications as plain data, shared by the world (which simulates the sensor) and the
robot (which knows its own sensor's datasheet, never the world's truth).  No pybullet here.

    FETCH_LASER                 # Fetch's base laser, a SICK TiM571, as mounted on Fetch
    beam_angles(FETCH_LASER)    # beam directions in the base frame (rad, counter-clockwise)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LaserSpec:
    fov_deg: float  # field of view, centred on the base's forward axis
    step_deg: float  # angle between neighbouring beams
    min_range: float  # m; readings below it are invalid
    max_range: float  # m; "no return" is reported as exactly max_range
    range_sigma: float  # m, 1-sigma statistical range error
    mount_x: float  # m ahead of the base centre
    mount_z: float  # m above the floor
    rate_hz: float  # scans per second
    range_systematic: float = 0.0  # m, the bound of a unit's systematic range error (+-)

    @property
    def beams(self) -> int:
        return int(round(self.fov_deg / self.step_deg)) + 1


# SICK TiM571 (Fetch's base laser).  From SICK's TiM5xx documentation:
# - angular step 0.33 deg and 15 Hz: TiM55x/56x/57x Technical Information 8015883 ("scan
#   frequency of 15 Hz and angular resolution of 0.3 deg (TiM56x/TiM57x)", 16.2 kHz spot rate);
# - range 0.05-25 m, measurement error statistical (1 sigma) 20 mm, systematic +-60 mm (TiM5xx
#   data sheet; TiM571-2050101 online data sheet, Performance).  The world gives each unit its
#   own systematic offset within that bound (world/flaws.py); the mind knows only the bound.
# Field of view: the TiM571 sweeps 270 deg, but Fetch's base shell leaves 220 deg (fetch_gazebo
# fetch.gazebo.xacro: 662 samples over +-1.91986 rad, range 0.05-25 m, Gaussian noise 0.02 m).
# Mount: fetch_description robots/fetch.urdf, laser_joint xyz="0.235 0 0.2878" from base_link
# (mounted upside down, rpy="pi 0 0"; the ranges here are already in counter-clockwise order).
FETCH_LASER = LaserSpec(fov_deg=220.0, step_deg=1.0 / 3.0, min_range=0.05, max_range=25.0, range_sigma=0.02,
                        mount_x=0.235, mount_z=0.2878, rate_hz=15.0, range_systematic=0.060)


def beam_angles(spec: LaserSpec) -> np.ndarray:
    """Beam directions in the base frame, right to left (rad)."""
    half = math.radians(spec.fov_deg) / 2
    return np.linspace(-half, half, spec.beams)
