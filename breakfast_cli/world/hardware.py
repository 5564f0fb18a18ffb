"""The robot's sensors and motors: the only door between the robot's mind and the world.

    hw = Hardware(body, scene, seed, laser=LASER, odometry=odometry_model, mocap=False)
    hw.sim_time, hw.dt, hw.step(steps), hw.set_time_step(dt)       # the clock
    hw.set_joint_targets({...}), hw.command_base(v, w)              # motors
    hw.finger_command(target, force), hw.finger_relax()
    hw.encoders(names) -> {name: reading}                          # joint encoders
    hw.gripper_width(), hw.finger_contacts()                        # finger encoders, touch
    hw.odometry() -> (x, y, yaw) in the odometry frame              # wheel odometry
    hw.laser_scan() -> np.ndarray of ranges (m)                     # planar laser
    hw.camera_frame(mode="vga") -> Frame with pose=None             # head RGB-D (no pose!);
                                                                    # mode "qvga": 320x240
    hw.mocap_pose() -> (x, y, yaw)                                  # ideal robot only: a
                                                                    # motion-capture oracle
    hw.stamp(tag)                                                   # mark a moment (scoring)

`on_frame` (world side, for a video) is handed each frame's colour image as the robot takes
it; it returns nothing to the robot.

A camera frame carries no pose: the mind works out where its camera was from its own
estimate and kinematics.  `mocap_pose` exists only for the ideal robot (the comparison
baseline, as if the room had a motion-capture system); the realistic robot's Hardware
refuses it.  Everything returned is a fresh value (tuples, arrays): no handle to a body or
client leaks through.
"""

from __future__ import annotations

import dataclasses

from breakfast_cli.world.body import RobotBody


class NoSuchSensor(RuntimeError):
    pass


class Hardware:
    def __init__(self, body: RobotBody, scene, seed: int = 0, laser=None, odometry=None, mocap: bool = False,
                 truth_log=None, on_frame=None):
        self._body = body
        self._on_frame = on_frame  # world side: a recorder given each frame's colour image (keeps a copy)
        self._log = truth_log  # world-side recorder of ground truth at the robot's moments
        self._scene = scene
        self._seed = int(seed)
        self._laser = laser  # (spec, rng) or None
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

    # -- motors -----------------------------------------------------------------------
    def set_joint_targets(self, values: dict[str, float]) -> None:
        self._body.set_joint_targets(values)

    def command_base(self, v: float, w: float) -> None:
        self._body.command_base(v, w)

    def finger_command(self, target: float, force: float, max_velocity: float = 0.1) -> None:
        self._body.finger_command(target, force, max_velocity)

    def finger_relax(self) -> None:
        self._body.finger_relax()

    # -- sensors ----------------------------------------------------------------------
    def encoders(self, names) -> dict[str, float]:
        return dict(self._body.encoders(list(names)))

    def gripper_width(self) -> float:
        return float(self._body.gripper_width())

    def finger_contacts(self) -> tuple[int, int]:
        return tuple(self._body.finger_contacts())

    def joint_limits(self, names) -> dict[str, tuple[float, float]]:
        return {n: tuple(self._body.limits[n]) for n in names}

    def odometry(self) -> tuple[float, float, float]:
        if self._odometry is None:
            raise NoSuchSensor("this robot has no wheel odometry model")
        return tuple(float(v) for v in self._odom)

    def laser_scan(self):
        if self._laser is None:
            raise NoSuchSensor("this robot has no laser scanner")
        from breakfast_cli.world.laser import scan

        spec, rng = self._laser
        self._scans += 1
        return scan(self._body.client, self._body.true_base_pose(), spec, rng, ignore_body=self._body.body)

    def camera_frame(self, mode: str = "vga"):
        """One RGB-D frame in one of the camera's output modes: "vga" 640x480, "qvga" 320x240."""
        from breakfast_cli.world.camera import CAMERA_MODES, CameraPose, render_rgbd

        if mode not in CAMERA_MODES:
            raise ValueError(f"unknown camera mode '{mode}' (modes: {', '.join(CAMERA_MODES)})")
        pose = CameraPose.from_eye_forward_up(*self._body.true_camera_pose())
        self._renders += 1
        frame = render_rgbd(self._body.client, pose, seed=self._seed * 100003 + self._renders,
                            intrinsics=CAMERA_MODES[mode])
        if self._log is not None:
            self._log.snapshot(f"frame:{self._renders}")
        if self._on_frame is not None:
            self._on_frame(frame.rgb)
        return dataclasses.replace(frame, pose=None, label_mask=None, index=self._renders)

    def stamp(self, tag: str) -> None:
        """Mark a moment (a grasp closing, a release): the world logs its truth; nothing returns."""
        if self._log is not None:
            self._log.snapshot(tag)

    def mocap_pose(self) -> tuple[float, float, float]:
        if not self._mocap:
            raise NoSuchSensor("only the ideal robot has a motion-capture pose")
        return tuple(float(v) for v in self._body.true_base_pose())

    @property
    def scans(self) -> int:
        return self._scans
