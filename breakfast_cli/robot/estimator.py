"""Where the robot believes its base is: the localiser the navigator and the arm act on.

    loc = make_localiser("realistic" | "ideal", scene, start_pose, seed, grid=site.occupancy())
    loc.on_motion(hardware)   # after every step: odometry in, laser scans when they are due
    loc.pose() -> (x, y, yaw) # the estimate, in the map frame
    loc.correct_now(hardware) # take a laser scan now (before a look or a place)

After every laser correction the realistic localiser publishes its belief (pose, the odometry
it corrected, the particles: Localiser.snapshot) through the hardware, for a recording; what
it publishes goes one way and changes nothing.

- ideal: reads the hardware's motion-capture pose (the comparison baseline only);
- realistic: wheel odometry corrected by laser scans matched against the map (Monte Carlo
  localisation, breakfast_cli.robot.localisation), started from the known dock pose.
"""

from __future__ import annotations

from breakfast_cli.base.planar import between as _between, compose as _compose


class MocapLocaliser:
    """The ideal robot: its pose from a motion-capture system (the hardware's oracle)."""

    kind = "ideal"

    def __init__(self, start_pose):
        self._pose = tuple(start_pose)

    def on_motion(self, hw) -> None:
        self._pose = hw.mocap_pose()

    def correct_now(self, hw) -> None:
        self._pose = hw.mocap_pose()

    def pose(self):
        return self._pose


class OdometryLocaliser:
    """Dead reckoning: the start pose followed by what the wheel odometry reports."""

    kind = "odometry"

    def __init__(self, start_pose):
        self._start = tuple(start_pose)
        self._odom0 = None
        self._pose = tuple(start_pose)

    def on_motion(self, hw) -> None:
        odom = hw.odometry()
        if self._odom0 is None:
            self._odom0 = odom
        self._pose = _compose(self._start, _between(self._odom0, odom))

    def correct_now(self, hw) -> None:
        self.on_motion(hw)

    def pose(self):
        return self._pose


class LaserLocaliser:
    """The realistic robot: odometry every tick, a laser scan whenever the filter wants one
    (after enough motion, as AMCL), matched against the map by Monte Carlo localisation."""

    kind = "realistic"

    def __init__(self, scene, start_pose, seed: int = 0, grid=None):
        import numpy as np

        from breakfast_cli.body.sensors import FETCH_LASER
        from breakfast_cli.robot.localisation import Localiser

        self._loc = Localiser(scene, FETCH_LASER, np.random.default_rng([seed, 0xA3C1]), start_pose, grid=grid)
        self._period = 1.0 / FETCH_LASER.rate_hz  # a scan is there to use at the laser's rate only
        self._next_scan = 0.0
        self.scans = 0
        # The whole scan, for the local costmap (robot/costmap.py): every beam is cast, though the
        # filter reads its 30.  Each beam reads what it would alone and the laser's noise moves on
        # as far, so the filter sees exactly what it saw when only its beams were cast.
        self.last_scan = None  # (pose believed after it, ranges, sim time)

    def on_motion(self, hw) -> None:
        self._loc.on_odometry(hw.odometry())
        if hw.sim_time + 1e-9 >= self._next_scan:
            self._next_scan = hw.sim_time + self._period
            if self._loc.wants_scan():
                ranges = hw.laser_scan()
                self._loc.on_scan(ranges)
                self.scans += 1
                self.last_scan = (self._loc.pose(), ranges, hw.sim_time)
                hw.publish("localisation", self._loc.snapshot())

    def look_now(self, hw):
        """A scan now, for the costmap alone (standing, waiting for the way to clear)."""
        self._loc.on_odometry(hw.odometry())
        ranges = hw.laser_scan()
        self.last_scan = (self._loc.pose(), ranges, hw.sim_time)
        return self.last_scan

    def correct_now(self, hw) -> None:
        """Before a look or a place: one more scan if the filter wants it and the laser has one."""
        self._loc.on_odometry(hw.odometry())
        if hw.sim_time + 1e-9 >= self._next_scan and self._loc.wants_scan():
            self._next_scan = hw.sim_time + self._period
            self._loc.on_scan(hw.laser_scan(self._loc.scan_beams()))
            self.scans += 1
            hw.publish("localisation", self._loc.snapshot())

    def pose(self):
        return self._loc.pose()


def make_localiser(kind: str, scene, start_pose, seed: int = 0, grid=None):
    """``grid``: the site's map (breakfast_cli.house.site.Site.occupancy()) the laser is matched
    against; without it, the scene's floor plan."""
    if kind == "ideal":
        return MocapLocaliser(start_pose)
    if kind == "odometry":
        return OdometryLocaliser(start_pose)
    return LaserLocaliser(scene, start_pose, seed, grid=grid)
