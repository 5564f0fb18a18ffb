"""The simulated household and Fetch as a ROS 1 node: what fetch_gazebo is to a Fetch owner.

    python -m breakfast_cli ros-driver [--household tidy|cluttered] [--scene FILE] [--seed S]

It wraps the world's Hardware (breakfast_cli.world.hardware, the realistic robot) and runs
its physics free, paced to `rate` times real time, publishing in simulated time:

    /clock            rosgraph_msgs/Clock        every physics step (120 Hz of simulated time)
    /joint_states     sensor_msgs/JointState     every physics step: arm, torso, head, fingers
    /odom             nav_msgs/Odometry          60 Hz: the wheel odometry (with its slip)
    /base_scan        sensor_msgs/LaserScan      15 Hz: the planar laser, 661 beams
    /head_camera/rgb/image_raw, /head_camera/depth_registered/image_raw (+ camera_info)
                      sensor_msgs/Image rgb8 and 32FC1 m, 640x480, 15 Hz while someone subscribes

and serving /cmd_vel (geometry_msgs/Twist; the base stops when none came for CMD_VEL_TIMEOUT),
arm_controller, torso_controller and head_controller/follow_joint_trajectory
(control_msgs/FollowJointTrajectory: the trajectory is followed by the joints' position
servos, a new goal preempts the running one) and gripper_controller/gripper_action
(control_msgs/GripperCommand: done when it reaches its gap or stalls).  /robot_description
holds the robot's URDF with Fetch's joint names; /use_sim_time is set.

The world's truth stays here: the simulated person brings what the robot asks for
(/breakfast/ask_user), the truth log snapshots the robot's moments (/breakfast/stamp) and its
camera frames, and when the node stops (Ctrl-C, SIGTERM) it scores the robot's last report
(/breakfast/report) against the world and prints the outcome.
"""

from __future__ import annotations

import json
import math
import signal
import threading
import time
from types import SimpleNamespace

from breakfast_cli.ros_msgs import fetch as F

PHYSICS_HZ = 120  # the physics step the robot works at (its executor's TIME_STEP)
ODOM_EVERY, SCAN_EVERY, CAMERA_EVERY = 2, 8, 8  # physics steps between messages
CMD_VEL_TIMEOUT = 0.5  # simulated s without a /cmd_vel: the base brakes (a dead mind stops it)
GRIPPER_STALL_TIME = 0.2  # s a gripper goal must be stalled before it is done (as stall_timeout)


def _fetch_urdf() -> str:
    """The robot's URDF with Fetch's joint names (what a Fetch's /robot_description holds)."""
    import xml.etree.ElementTree as ET

    from breakfast_cli.robot.spec import URDF

    root = ET.fromstring(URDF.read_text())
    for j in root.iter("joint"):
        j.set("name", F.JOINT_NAMES.get(j.get("name"), j.get("name")))
    for m in root.iter("mimic"):
        m.set("joint", F.JOINT_NAMES.get(m.get("joint"), m.get("joint")))
    return ET.tostring(root, encoding="unicode")


class _Trajectory:
    """A FollowJointTrajectory goal being followed: piecewise-linear in time between its points."""

    def __init__(self, gh, joints, start: dict, t0: float, points):
        self.gh, self.joints = gh, joints
        self.times = [t0] + [t0 + p.time_from_start.to_sec() for p in points]
        self.knots = [[start[j] for j in joints]] + [list(p.positions) for p in points]

    def at(self, t: float) -> dict:
        times, knots = self.times, self.knots
        if t >= times[-1]:
            q = knots[-1]
        else:
            k = max(i for i in range(len(times)) if times[i] <= t)
            s = (t - times[k]) / max(times[k + 1] - times[k], 1e-9)
            q = [a + (b - a) * s for a, b in zip(knots[k], knots[k + 1])]
        return dict(zip(self.joints, q))

    def done(self, t: float) -> bool:
        return t >= self.times[-1]


class SimulatedFetch:
    def __init__(self, world, body, hw, log, info: dict, rate: float = 1.0, node: str = "fetch_sim"):
        import actionlib
        import rospy
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, Image, JointState, LaserScan
        from std_msgs.msg import String

        self.world, self.body, self.hw, self.log, self.info = world, body, hw, log, info
        self.rate = float(rate)
        self._rospy = rospy
        rospy.init_node(node, anonymous=False, disable_signals=True)
        rospy.set_param("/use_sim_time", True)
        rospy.set_param("/robot_description", _fetch_urdf())
        for ns in F.ACTIONS:  # finished goals leave the status list soon (the mind streams goals)
            rospy.set_param(f"{ns}/status_list_timeout", 0.5)
        q = dict(queue_size=4)
        self.pub = {F.CLOCK: rospy.Publisher(F.CLOCK, Clock, **q), F.JOINT_STATES: rospy.Publisher(F.JOINT_STATES, JointState, **q),
                    F.ODOM: rospy.Publisher(F.ODOM, Odometry, **q), F.SCAN: rospy.Publisher(F.SCAN, LaserScan, **q),
                    F.RGB: rospy.Publisher(F.RGB, Image, queue_size=2), F.DEPTH: rospy.Publisher(F.DEPTH, Image, queue_size=2),
                    F.RGB_INFO: rospy.Publisher(F.RGB_INFO, CameraInfo, **q),
                    F.DEPTH_INFO: rospy.Publisher(F.DEPTH_INFO, CameraInfo, **q)}
        self.sent = {t: 0 for t in self.pub}  # messages published per topic (the rates)
        self._lock = threading.Lock()
        self._inbox: list = []  # (op, args) from rospy's threads, done in the physics loop
        self.received = {"cmd_vel": 0, "goals": {ns: 0 for ns in F.ACTIONS}, "stamps": 0}
        self.report = None
        self.subs = [rospy.Subscriber(F.CMD_VEL, Twist, self._on_twist, queue_size=10),
                     rospy.Subscriber(F.STAMP, String, lambda m: self._post("stamp", m.data), queue_size=100),
                     rospy.Subscriber(F.ASK_USER, String, lambda m: self._post("ask_user", m.data), queue_size=10),
                     rospy.Subscriber(F.REPORT, String, self._on_report, queue_size=2)]
        self.servers = {}
        for ns, joints in F.TRAJECTORY_ACTIONS.items():
            self.servers[ns] = actionlib.ActionServer(
                ns, FollowJointTrajectoryAction, lambda gh, ns=ns: self._post("trajectory", ns, gh),
                lambda gh, ns=ns: self._post("cancel", ns, gh), auto_start=False)
        self.servers[F.GRIPPER_ACTION] = actionlib.ActionServer(
            F.GRIPPER_ACTION, GripperCommandAction, lambda gh: self._post("gripper", gh),
            lambda gh: self._post("cancel", F.GRIPPER_ACTION, gh), auto_start=False)
        self._msg = SimpleNamespace(Clock=Clock, JointState=JointState, Odometry=Odometry, LaserScan=LaserScan,
                                    Image=Image, CameraInfo=CameraInfo)
        self._targets = {n: v for n, v in hw.encoders([n for n in F.JOINT_NAMES if "finger" not in n]).items()}
        self._active: dict = {}  # action name -> _Trajectory
        self._gripper = None  # [goal handle, goal gap, stalled since]
        self._twist, self._twist_at = (0.0, 0.0), -1.0
        self._stop = threading.Event()
        self._steps = 0
        self._last_odom = None
        for s in self.servers.values():
            s.start()

    # -- from rospy's threads ---------------------------------------------------------------
    def _post(self, op, *args) -> None:
        with self._lock:
            self._inbox.append((op, args))

    def _on_twist(self, m) -> None:
        self._post("twist", float(m.linear.x), float(m.angular.z))

    def _on_report(self, m) -> None:
        try:
            self.report = json.loads(m.data)
        except ValueError:
            pass

    def stop(self, *_):
        self._stop.set()

    # -- the physics loop -------------------------------------------------------------------
    def _apply(self, t: float) -> None:
        with self._lock:
            inbox, self._inbox = self._inbox, []
        for op, args in inbox:
            if op == "twist":
                self.received["cmd_vel"] += 1
                self._twist, self._twist_at = args, t
                self.hw.command_base(*args)
            elif op == "trajectory":
                ns, gh = args
                self.received["goals"][ns] += 1
                self._start_trajectory(ns, gh, t)
            elif op == "gripper":
                self.received["goals"][F.GRIPPER_ACTION] += 1
                self._start_gripper(args[0])
            elif op == "cancel":
                self._cancel(*args)
            elif op == "stamp":
                self.received["stamps"] += 1
                doc = json.loads(args[0])
                if "image" in doc:  # the mind's number for one of the camera's images
                    truth = self.log.entries.get(f"image:{int(doc['image'])}")
                    if truth is not None:
                        self.log.entries[str(doc["tag"])] = truth
                else:
                    self.hw.stamp(str(doc["tag"]))
            elif op == "ask_user":
                doc = json.loads(args[0])
                self.hw.ask_user(str(doc["item"]), doc.get("slot"))

    def _start_trajectory(self, ns, gh, t) -> None:
        from control_msgs.msg import FollowJointTrajectoryResult

        traj = gh.get_goal().trajectory
        names = [F.MIND_NAMES.get(n) for n in traj.joint_names]
        if None in names or set(names) - set(F.TRAJECTORY_ACTIONS[ns]) or not traj.points:
            gh.set_rejected(FollowJointTrajectoryResult(error_code=FollowJointTrajectoryResult.INVALID_JOINTS,
                                                        error_string=f"{ns} moves {', '.join(F.TRAJECTORY_ACTIONS[ns])}"))
            return
        gh.set_accepted()
        old = self._active.pop(ns, None)
        if old is not None:  # preempted: the new one starts where the old one had got to
            self._targets.update(old.at(t))
            old.gh.set_canceled(text="preempted by a new goal")
        self._active[ns] = _Trajectory(gh, names, self._targets, t, traj.points)

    def _start_gripper(self, gh) -> None:
        from control_msgs.msg import GripperCommandResult

        cmd = gh.get_goal().command
        gh.set_accepted()
        if self._gripper is not None:
            self._gripper[0].set_canceled(text="preempted by a new goal")
            self._gripper = None
        if cmd.max_effort <= F.RELAX_EFFORT:  # slack fingers: the pads' stuck contacts let go
            self.hw.gripper_relax()
            s = self.hw.gripper_state()
            gh.set_succeeded(GripperCommandResult(position=s["position"], effort=s["effort"]))
            return
        self.hw.gripper_command(float(cmd.position) / 2, float(cmd.max_effort))
        self._gripper = [gh, float(cmd.position), None]

    def _cancel(self, ns, gh) -> None:
        t = self.hw.sim_time
        if ns == F.GRIPPER_ACTION:
            if self._gripper is not None and self._gripper[0] == gh:
                self._gripper = None
                gh.set_canceled()
            return
        run = self._active.get(ns)
        if run is not None and run.gh == gh:
            self._targets.update(run.at(t))  # hold where it is
            self.hw.set_joint_targets({n: self._targets[n] for n in run.joints})
            del self._active[ns]
            gh.set_canceled()

    def _advance(self, t: float) -> None:
        from control_msgs.msg import FollowJointTrajectoryResult, GripperCommandResult

        targets = {}
        for ns, run in list(self._active.items()):
            targets.update(run.at(t))
            if run.done(t):
                del self._active[ns]
                run.gh.set_succeeded(FollowJointTrajectoryResult(error_code=0))
        if targets:
            self._targets.update(targets)
            self.hw.set_joint_targets(targets)
        if self._twist != (0.0, 0.0) and t - self._twist_at > CMD_VEL_TIMEOUT:
            self._twist = (0.0, 0.0)
            self.hw.command_base(0.0, 0.0)
        if self._gripper is not None:
            gh, _, since = self._gripper
            s = self.hw.gripper_state()
            if s["stalled"] and since is None:
                self._gripper[2] = t
            elif not s["stalled"]:
                self._gripper[2] = None
            if s["reached_goal"] or (s["stalled"] and t - self._gripper[2] >= GRIPPER_STALL_TIME):
                self._gripper = None
                gh.set_succeeded(GripperCommandResult(position=s["position"], effort=s["effort"], stalled=s["stalled"],
                                                      reached_goal=s["reached_goal"]))

    def _publish(self, name, msg) -> None:
        self.pub[name].publish(msg)
        self.sent[name] += 1

    def _publish_sensors(self, t: float) -> None:
        import pybullet as p
        import rospy

        m = self._msg
        stamp = rospy.Time.from_sec(t)
        self._publish(F.CLOCK, m.Clock(clock=stamp))
        names = list(F.JOINT_NAMES)
        enc = self.hw.encoders(names)
        body = self.body
        states = p.getJointStates(body.body, [body.joints[n] for n in names], physicsClientId=body.client)
        js = m.JointState(name=[F.JOINT_NAMES[n] for n in names], position=[enc[n] for n in names],
                          velocity=[s[1] for s in states], effort=[abs(s[3]) for s in states])
        js.header.stamp = stamp
        self._publish(F.JOINT_STATES, js)
        k = self._steps
        if k % ODOM_EVERY == 0:
            self._publish(F.ODOM, self._odometry(stamp, t))
        if k % SCAN_EVERY == 0:
            self._publish(F.SCAN, self._scan(stamp))
        if k % CAMERA_EVERY == CAMERA_EVERY // 2 and (self.pub[F.RGB].get_num_connections() or self.pub[F.DEPTH].get_num_connections()):
            self._camera(stamp)

    def _odometry(self, stamp, t: float):
        x, y, yaw = self.hw.odometry()
        o = self._msg.Odometry()
        o.header.stamp, o.header.frame_id, o.child_frame_id = stamp, "odom", "base_link"
        o.pose.pose.position.x, o.pose.pose.position.y = x, y
        o.pose.pose.orientation.z, o.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        if self._last_odom is not None:
            (t0, x0, y0, yaw0) = self._last_odom
            dt = max(t - t0, 1e-9)
            c, s = math.cos(yaw), math.sin(yaw)
            o.twist.twist.linear.x = (c * (x - x0) + s * (y - y0)) / dt
            o.twist.twist.angular.z = ((yaw - yaw0 + math.pi) % (2 * math.pi) - math.pi) / dt
        self._last_odom = (t, x, y, yaw)
        return o

    def _scan(self, stamp):
        from breakfast_cli.sensors_spec import FETCH_LASER, beam_angles

        ranges = self.hw.laser_scan()
        angles = beam_angles(FETCH_LASER)
        s = self._msg.LaserScan()
        s.header.stamp, s.header.frame_id = stamp, "laser_link"
        s.angle_min, s.angle_max = float(angles[0]), float(angles[-1])
        s.angle_increment = float((angles[-1] - angles[0]) / (len(angles) - 1))
        s.time_increment, s.scan_time = 0.0, 1.0 / FETCH_LASER.rate_hz
        s.range_min, s.range_max = float(FETCH_LASER.min_range), float(FETCH_LASER.max_range)
        s.ranges = [float(r) for r in ranges]
        return s

    def _camera(self, stamp) -> None:
        import numpy as np

        frame = self.hw.camera_frame("vga")
        # the truth log took it as frame:<n>; the mind numbers its frames itself and names the image by stamp
        self.log.entries[f"image:{stamp.to_nsec()}"] = self.log.entries.pop(f"frame:{frame.index}")
        i = frame.intrinsics
        info = self._msg.CameraInfo(height=i.height, width=i.width, distortion_model="plumb_bob",
                                    D=[0.0] * 5, K=[i.fx, 0, i.cx, 0, i.fy, i.cy, 0, 0, 1],
                                    R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=[i.fx, 0, i.cx, 0, 0, i.fy, i.cy, 0, 0, 0, 1, 0])
        info.header.stamp, info.header.frame_id = stamp, "head_camera_rgb_optical_frame"
        rgb = self._msg.Image(height=i.height, width=i.width, encoding="rgb8", is_bigendian=0, step=3 * i.width,
                              data=np.ascontiguousarray(frame.rgb, dtype=np.uint8).tobytes())
        depth = self._msg.Image(height=i.height, width=i.width, encoding="32FC1", is_bigendian=0, step=4 * i.width,
                                data=np.ascontiguousarray(frame.depth, dtype="<f4").tobytes())
        for img in (rgb, depth):
            img.header.stamp, img.header.frame_id = stamp, "head_camera_rgb_optical_frame"
        self._publish(F.RGB_INFO, info)
        self._publish(F.DEPTH_INFO, info)
        self._publish(F.RGB, rgb)
        self._publish(F.DEPTH, depth)

    def run(self) -> None:
        """Step and publish until stopped, paced to `rate` x real time (slower if the CPU is)."""
        rospy = self._rospy
        t0, w0 = self.hw.sim_time, time.monotonic()
        self._publish_sensors(t0)
        self.wall0, self.cpu0 = w0, time.process_time()
        while not self._stop.is_set() and not rospy.is_shutdown():
            t = self.hw.sim_time
            self._apply(t)
            self._advance(t)
            self.hw.step(1)
            self._steps += 1
            self._publish_sensors(self.hw.sim_time)
            ahead = (self.hw.sim_time - t0) / self.rate - (time.monotonic() - w0)
            if ahead > 0:
                time.sleep(ahead)
        self.wall_seconds = time.monotonic() - w0
        self.cpu_seconds = time.process_time() - self.cpu0
        self.sim_seconds = self.hw.sim_time - t0

    def close(self) -> None:
        self._rospy.signal_shutdown("driver stopped")

    # -- the outcome ----------------------------------------------------------------------------
    def outcome(self) -> dict:
        """The robot's last report scored against the world's truth (None without a report)."""
        doc = {"sim_seconds": round(self.sim_seconds, 2), "wall_seconds": round(self.wall_seconds, 2),
               "cpu_seconds": round(self.cpu_seconds, 2),
               "real_time_factor": round(self.sim_seconds / max(self.wall_seconds, 1e-9), 3),
               "published": dict(self.sent),
               "rates_hz": {k: round(v / max(self.wall_seconds, 1e-9), 1) for k, v in self.sent.items()},
               "rates_sim_hz": {k: round(v / max(self.sim_seconds, 1e-9), 1) for k, v in self.sent.items()},
               "received": self.received, "robot": self.info}
        if self.report is None:
            return {"scored": False, **doc}
        from breakfast_cli.world.scoring import score

        result = score(report_from_doc(self.report), self.log, self.world, self.info)
        return {"scored": True, **result.to_json(), **doc, "robot": result.robot}


def report_from_doc(doc: dict):
    """The mind's report (breakfast_cli.ros_mind.report_doc) as the scorer reads it."""
    objects = []
    for o in doc["objects"]:
        tries = [SimpleNamespace(**t) for t in o.pop("tries")]
        objects.append(SimpleNamespace(tries=tries, **o))
    checks = [{**c, "base": tuple(c["base"]), "eye": None if c.get("eye") is None else tuple(c["eye"])}
              for c in doc["checks"]]
    return SimpleNamespace(objects=objects, checks=checks, log=list(doc["log"]), sim_seconds=float(doc["sim_seconds"]),
                           wall_seconds=float(doc["wall_seconds"]))


def run_driver(scene, catalog, seed: int = 0, robot_seed: int = 0, rate: float = 1.0, ready=None) -> dict:
    """Build the household, serve it as a simulated Fetch until SIGINT/SIGTERM; the outcome."""
    from breakfast_cli.episode import build_hardware
    from breakfast_cli.resources import household_label
    from breakfast_cli.world.user import pose_by_hand
    from breakfast_cli.world.world import open_world

    # the person parked the robot at the dock by hand: it stands a little off the pose the mind
    # is told (the scene's dock), as in-process the told pose is a little off the true one
    start = pose_by_hand(scene.robot_start, seed)
    info = {"kind": "realistic", "household": household_label(scene.source), "robot_seed": robot_seed,
            "recovery": None, "calibrated": False, "over": "ros"}
    with open_world(scene, catalog, seed=seed) as world:
        body, hw, log, _ = build_hardware(world, "realistic", seed, robot_seed, start=start)
        hw.set_time_step(1.0 / PHYSICS_HZ)
        node = SimulatedFetch(world, body, hw, log, info, rate=rate)
        old = {s: signal.signal(s, node.stop) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            if ready is not None:
                ready()
            node.run()
            return node.outcome()
        finally:
            for s, h in old.items():
                signal.signal(s, h)
            node.close()
