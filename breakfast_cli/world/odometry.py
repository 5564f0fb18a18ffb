"""Wheel odometry (world side): what a differential drive's encoders report while the floor slips.

    odo = WheelOdometry(start_pose, FETCH_SLIP, rng)   # start_pose: the base's true pose now
    odom_pose = odo.update(true_base_pose)     # call after every control tick

The odometry frame has its own origin: (0, 0, 0) where the base was when its driver started,
as a Fetch's base driver publishes /odom, never the base's pose in the map.  Where that is in
the map is the localiser's business (it publishes map->odom, robot/localisation.py).

Each call takes the base's true motion since the last call, turns it into the distances the
two wheels rolled over the floor, and corrupts them the way real wheels are wrong:

- systematic errors of this robot (Borenstein & Feng 1996, "Measurement and correction of
  systematic odometry errors in mobile robots", IEEE T-RA 12(6), the UMBmark paper): the
  average wheel diameter is off by E_s, the two diameters differ by E_d, the effective
  wheelbase differs from the nominal one by E_b.  They are drawn once from `rng` when the
  odometry is made, like a serial number, never per reading;
- random slip: each wheel's travel error is zero-mean Gaussian with a variance proportional
  to the distance that wheel rolled (Chong & Kleeman 1997, "Accurate odometry and error
  modelling for a mobile robot", ICRA).  Through the wheelbase this gives heading error that
  grows with distance driven, distance error that grows with turning, and their cross terms,
  and it does not depend on how often `update` is called.

Sideways motion of the base is not seen at all: a differential drive's encoders only know
forward travel and turning, so any lateral drift ends up as odometry error.  The encoders
integrate the nominal kinematics (nominal wheelbase, nominal diameters) as the robot's
driver would.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


_SLIP_BLOCK = 512  # updates' worth of slip draws taken at once


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass(frozen=True)
class OdometrySlip:
    wheelbase: float  # m, nominal distance between the drive wheels
    wheel_var_per_m: float  # m^2 of random travel error per metre a wheel rolls
    scale_sigma: float  # spread of E_s - 1 over robots (average diameter)
    diameter_ratio_sigma: float  # spread of E_d - 1 (right / left diameter)
    wheelbase_sigma: float  # spread of E_b - 1 (effective / nominal wheelbase)


# Fetch: wheelbase from fetch_description robots/fetch.urdf (l/r_wheel_joint at y = +-0.18738 m).
# The magnitudes are assumptions, not measurements of a Fetch: the residual systematic errors
# of a robot calibrated as in Borenstein & Feng (who report UMBmark calibration cutting the
# systematic return error by about an order of magnitude, from percent-level wheelbase and
# diameter errors), so wheel diameters within 0.1-0.2 % and the effective wheelbase within
# 0.3 % (1-sigma over robots); random slip 1e-5 m^2 per metre per wheel (about 3 mm per metre,
# 1-sigma, on a hard floor).  A 5 m straight drive then ends a few centimetres off, and every
# full turn in place adds about a degree of heading error.
FETCH_SLIP = OdometrySlip(wheelbase=0.37476, wheel_var_per_m=1e-5, scale_sigma=0.002, diameter_ratio_sigma=0.001,
                          wheelbase_sigma=0.003)


class WheelOdometry:
    def __init__(self, start_pose, slip: OdometrySlip, rng: np.random.Generator,
                 slip_rng: np.random.Generator | None = None):
        """`rng` draws this robot's systematic errors (seed it with the robot's seed);
        `slip_rng` (default: the same stream) the random slip of this run."""
        self.slip = slip
        self.rng = rng
        # this robot's systematic errors, fixed for its lifetime
        self.e_s = 1.0 + rng.normal(0.0, slip.scale_sigma)
        self.e_d = 1.0 + rng.normal(0.0, slip.diameter_ratio_sigma)
        self.e_b = 1.0 + rng.normal(0.0, slip.wheelbase_sigma)
        if slip_rng is not None:
            self.rng = slip_rng
        self._true = tuple(float(v) for v in start_pose)
        self.pose = (0.0, 0.0, 0.0)  # the odometry frame's own origin, where the base starts
        self.distance = 0.0  # true distance driven (m) and angle turned (rad), for reports
        self.turned = 0.0
        self._noise: list[float] = []  # slip draws taken ahead in blocks (the stream is the same)
        self._next = 0

    def _slip(self) -> tuple[float, float]:
        """The next two standard normals of the slip stream.  A block of them drawn at once is
        the same sequence as two at a time (numpy's Generator), at a fraction of the calls."""
        if self._next + 2 > len(self._noise):
            self._noise, self._next = self.rng.normal(0.0, 1.0, 2 * _SLIP_BLOCK).tolist(), 0
        k = self._next
        self._next = k + 2
        return self._noise[k], self._noise[k + 1]

    def update(self, true_pose) -> tuple[float, float, float]:
        x0, y0, t0 = self._true
        x1, y1, t1 = (float(v) for v in true_pose)
        self._true = (x1, y1, t1)
        c, s = math.cos(t0), math.sin(t0)
        forward = c * (x1 - x0) + s * (y1 - y0)  # lateral motion is invisible to the encoders
        dtheta = _wrap(t1 - t0)
        if forward == 0.0 and dtheta == 0.0:
            return self.pose
        self.distance += abs(forward)
        self.turned += abs(dtheta)
        sl = self.slip
        b_true = sl.wheelbase * self.e_b
        # what each wheel rolled over the floor ...
        right = forward + dtheta * b_true / 2
        left = forward - dtheta * b_true / 2
        # ... what its encoder counted: diameters off (E_s, E_d split between the wheels) ...
        right_m = right / (self.e_s * 2 / (1 / self.e_d + 1))
        left_m = left / (self.e_s * 2 / (self.e_d + 1))
        # ... and slip, a random walk in each wheel's travel
        n_right, n_left = self._slip()
        right_m += n_right * math.sqrt(sl.wheel_var_per_m * abs(right))
        left_m += n_left * math.sqrt(sl.wheel_var_per_m * abs(left))
        d = (right_m + left_m) / 2
        dth = (right_m - left_m) / sl.wheelbase
        xo, yo, to = self.pose
        mid = to + dth / 2
        self.pose = (xo + d * math.cos(mid), yo + d * math.sin(mid), _wrap(to + dth))
        return self.pose
