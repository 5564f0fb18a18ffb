"""The robot's sensors and motors: the only door between the robot's mind and the world.

    hw = Hardware(body, scene, seed, laser=LASER, odometry=odometry_model, mocap=False)
    hw.sim_time, hw.dt, hw.step(steps), hw.set_time_step(dt)       # the clock
    hw.set_joint_targets({...}), hw.command_base(v, w)              # motors
    hw.gripper_command(target, force), hw.gripper_relax()          # the gripper action's goal
    hw.encoders(names) -> {name: reading}                          # arm/torso/head/gripper only
    hw.gripper_state() -> {"position", "effort", "stalled", "reached_goal"}   # as a Fetch's
                                                                    # gripper action reports
    hw.odometry() -> (x, y, yaw) in the odometry frame              # wheel odometry
    hw.laser_scan(beams=None) -> np.ndarray of ranges (m)           # planar laser; with beam
                                                                    # indices only those cast
    hw.camera_frame(mode="vga") -> Frame with pose=None             # head RGB-D (no pose!);
                                                                    # mode "qvga": 320x240
    hw.mocap_pose() -> (x, y, yaw)                                  # ideal robot only: a
                                                                    # motion-capture oracle
    hw.stamp(tag)                                                   # mark a moment (scoring)
    hw.ask_user(item, slot)                                         # the person brings it
    hw.publish(topic, data)                                         # the mind's one-way outlet

The mind never holds this object: breakfast_cli.world.driver serves it over a channel, and
the mind gets a breakfast_cli.port.FetchPort.  `observers` (world side: a video, a GUI, a
recording, a dataset) are handed each frame (with its true pose), each scan and odometry reading,
whatever the mind publishes, and each motor command it sends (``on_command``: "joints",
"base", "gripper"); they return nothing to the robot.

A camera frame carries no pose: the mind works out where its camera was from its own
estimate and kinematics.  `mocap_pose` exists only for the ideal robot (the comparison
baseline, as if the room had a motion-capture system); the realistic robot's Hardware
refuses it.  Everything returned is a fresh value (tuples, arrays): no handle to a body or
client leaks through.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from breakfast_cli.port.fetch import SENSED, NoSuchSensor, gripper_state_of
from breakfast_cli.world.body import RobotBody


__all__ = ["Hardware", "NoSuchSensor"]


class Hardware:
    def __init__(self, body: RobotBody, scene, seed: int = 0, laser=None, odometry=None, mocap: bool = False,
                 truth_log=None, observers=(), user=None):
        self._body = body
        self._observers = tuple(observers)  # world side: each gets what the robot senses and says
        # whether some observer takes sensor readings (a recording, a GUI): it gets whole scans
        self._sensor_watchers = any(hasattr(o, "on_sensor") for o in self._observers)
        self._user = user  # the person: brings what the robot asks for
        self._gripper_goal = None  # the gap (m) the last gripper command asked for
        self._log = truth_log  # world-side recorder of ground truth at the robot's moments
        self._scene = scene
        self._seed = int(seed)
        self._laser = laser  # (spec, rng[, range bias]) or None
        self._odometry = odometry  # world-side model: update(true_pose) -> odom pose
        self._mocap = mocap
        self._renders = 0
        self._scans = 0
        if self._odometry is not None:
            self._odom = self._odometry.update(body.true_base_pose())

    # -- clock ------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        return self._body.sim_time

    @property
    def dt(self) -> float:
        return self._body.dt

    def set_time_step(self, dt: float) -> None:
        self._body.set_time_step(dt)

    def step(self, steps: int = 1) -> None:
        self._body.step(steps)
        if self._log is not None:
            self._log.after_step()  # world side: what the robot touched (scoring only)
        if self._odometry is not None:
            self._odom = self._odometry.update(self._body.true_base_pose())
            if self._observers:
                self._tell("on_sensor", "odometry", {"pose": tuple(float(v) for v in self._odom)})

    def _tell(self, method: str, *args) -> None:
        t = self._body.sim_time
        for obs in self._observers:
            fn = getattr(obs, method, None)
            if fn is not None:
                fn(t, *args)

    # -- motors -----------------------------------------------------------------------
    def set_joint_targets(self, values: dict[str, float]) -> None:
        self._body.set_joint_targets(values)
        if self._observers:  # what the mind commanded (a dataset's action), one way
            self._tell("on_command", "joints", {k: float(v) for k, v in values.items()})

    def command_base(self, v: float, w: float) -> None:
        self._body.command_base(v, w)
        if self._observers:
            self._tell("on_command", "base", {"linear": float(v), "angular": float(w)})

    def gripper_command(self, target: float, force: float, max_velocity: float = 0.1) -> None:
        """A gripper action goal: each finger to `target` (m from the middle) with at most `force` N."""
        self._gripper_goal = (2 * float(target), float(force))
        self._body.finger_command(target, force, max_velocity)
        if self._observers:
            self._tell("on_command", "gripper", {"opening": 2 * float(target), "effort": float(force)})

    def gripper_relax(self) -> None:
        self._gripper_goal = None
        self._body.finger_relax()
        if self._observers:
            self._tell("on_command", "gripper", {"opening": None, "effort": 0.0})

    # -- sensors ----------------------------------------------------------------------
    def encoders(self, names) -> dict[str, float]:
        names = list(names)
        unknown = [n for n in names if n not in SENSED]
        if unknown:  # the base moves on planar joints in this simulation; a Fetch has no such encoders
            raise NoSuchSensor(f"no encoder on {', '.join(unknown)}")
        return {k: float(v) for k, v in self._body.encoders(names).items()}

    def gripper_state(self) -> dict:
        """What a Fetch's gripper action reports (control_msgs/GripperCommand feedback):
        the gap (m), the effort (N), stalled (pushing at its force limit and not moving),
        reached_goal (within the goal tolerance)."""
        width, speed, effort = self._body.gripper_reading()
        goal = self._gripper_goal
        return gripper_state_of(width, speed, effort, None if goal is None else goal[0])

    def joint_limits(self, names) -> dict[str, tuple[float, float]]:
        return {n: tuple(self._body.limits[n]) for n in names}

    def odometry(self) -> tuple[float, float, float]:
        if self._odometry is None:
            raise NoSuchSensor("this robot has no wheel odometry model")
        return tuple(float(v) for v in self._odom)

    def laser_scan(self, beams=None):
        """The planar scan; with `beams` (indices) only those beams are cast and the others come
        back NaN.  An observer taking sensor readings gets the whole scan (cast for it): the beams
        asked for read the same either way, and the noise stream moves on alike, so watching
        changes nothing."""
        if self._laser is None:
            raise NoSuchSensor("this robot has no laser scanner")
        from breakfast_cli.world.laser import scan

        spec, rng, *bias = self._laser  # (spec, rng) or (spec, rng, this unit's systematic range error)
        self._scans += 1
        full = beams is None or self._sensor_watchers
        ranges = scan(self._body.client, self._body.true_base_pose(), spec, rng, ignore_body=self._body.body,
                      beams=None if full else beams, range_bias=bias[0] if bias else 0.0)
        if self._sensor_watchers:
            self._tell("on_sensor", "scan", {"ranges": ranges.copy(), "spec": spec})
            if beams is not None:  # the robot gets what it asked for, as without observers
                asked = np.full(len(ranges), np.nan)
                keep = np.asarray(beams, dtype=np.int64)
                asked[keep] = ranges[keep]
                ranges = asked
        return ranges

    def camera_frame(self, mode: str = "vga"):
        """One RGB-D frame in one of the camera's output modes: "vga" 640x480, "qvga" 320x240."""
        from breakfast_cli.body.camera import CAMERA_MODES, CameraPose
        from breakfast_cli.world.camera import render_rgbd

        if mode not in CAMERA_MODES:
            raise ValueError(f"unknown camera mode '{mode}' (modes: {', '.join(CAMERA_MODES)})")
        pose = CameraPose.from_eye_forward_up(*self._body.true_camera_pose())
        self._renders += 1
        frame = render_rgbd(self._body.client, pose, seed=self._seed * 100003 + self._renders,
                            intrinsics=CAMERA_MODES[mode])
        if self._log is not None:
            self._log.snapshot(f"frame:{self._renders}")
        frame = dataclasses.replace(frame, label_mask=None, index=self._renders)
        if self._observers:
            self._tell("on_frame", frame)  # with its true pose: world side only
            self._tell("on_sensor", "joints", self._body.encoders(list(SENSED)))
        return dataclasses.replace(frame, pose=None)

    def stamp(self, tag: str) -> None:
        """Mark a moment (a grasp closing, a release): the world logs its truth; nothing returns."""
        if self._log is not None:
            self._log.snapshot(tag)

    def ask_user(self, item: str, slot) -> None:
        if self._user is None:
            raise NoSuchSensor("nobody is here to ask")
        self._user.bring(item, slot)

    def publish(self, topic: str, data) -> None:
        if self._observers:
            self._tell("on_publish", topic, data)

    def mocap_pose(self) -> tuple[float, float, float]:
        if not self._mocap:
            raise NoSuchSensor("only the ideal robot has a motion-capture pose")
        return tuple(float(v) for v in self._body.true_base_pose())

    @property
    def scans(self) -> int:
        return self._scans
