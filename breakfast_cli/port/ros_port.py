"""RosFetchPort: the robot's port over ROS 1, onto a Fetch (or the simulated one) at $ROS_MASTER_URI.

    port = RosFetchPort(confirm=ask, dry_run=False)   # the same methods as FetchPort
    ...                                               # the executor does not know which it has
    port.close()                                      # zero twist, goals cancelled, node down

It speaks only a Fetch's own interfaces (breakfast_cli.ros_msgs.fetch): it reads /joint_states,
/odom, /base_scan and the head camera, drives with /cmd_vel, moves the arm, torso and head
with FollowJointTrajectory goals and the gripper with GripperCommand goals.  Time is the
robot's: /clock when the graph runs in simulated time, else the wall clock; `step(n)` waits
until n control ticks of it have passed, as a real robot's time passes on its own.

Safety, on this side of the wire (the values are the module's constants, docs/ros.md):
- the base's twist is clamped to MAX_LINEAR and MAX_ANGULAR; a trajectory point is never
  reached faster than the joint's speed limit (MAX_JOINT_SPEED) allows;
- the base is stopped (a zero twist) and every goal cancelled on close: after the setup, on
  Ctrl-C, on any error;
- a watchdog thread checks every WATCHDOG_PERIOD s of wall time that /joint_states, /odom and
  /base_scan (and /clock in simulated time) keep coming; one silent for more than STALE_AFTER
  s stops the base and cancels the joint goals at once; the mind waits (its next call blocks)
  up to RESUME_WITHIN s more for the sensors to come back and then carries on, or raises
  RobotStopped and the command ends with one line;
- with `dry_run`, nothing is sent: commands are printed (one line each, at most a few per
  kind) instead of published;
- `confirm()` is called before the first command is sent (the CLI asks on the terminal unless
  --yes); a False answer raises RobotStopped before anything moved.
"""

from __future__ import annotations

import json
import math
import sys
import threading
import time

import numpy as np

from breakfast_cli.port.fetch import NoSuchSensor, gripper_state_of, sensed_joints
from breakfast_cli.ros_msgs import fetch as F

MAX_LINEAR = 0.7  # m/s, the base's forward/backward speed (a Fetch can do 1.0)
MAX_ANGULAR = 1.5  # rad/s, the base's turn rate
# rad/s (m/s for the torso): the joints' velocity limits in a Fetch's URDF
MAX_JOINT_SPEED = {"shoulder_pan": 1.256, "shoulder_lift": 1.454, "upperarm_roll": 1.571, "elbow_flex": 1.521,
                   "forearm_roll": 1.571, "wrist_flex": 2.268, "wrist_roll": 2.268, "torso_lift": 0.1,
                   "head_pan": 1.57, "head_tilt": 1.57}
MAX_GRIP_EFFORT = 60.0  # N, a Fetch gripper's most
STALE_AFTER = 0.5  # s of wall time without a sensor message: the base stops, the joint goals are cancelled
WATCHDOG_PERIOD = 0.05  # s between the watchdog's checks: the base is stopped within 0.55 s
RESUME_WITHIN = 3.0  # s more for the sensors to come back (the mind then carries on), else it gives up
TWIST_PERIOD = 0.1  # s: a moving base's twist is sent again this often (a Fetch brakes without one)
GOAL_PERIOD = 1.0 / 30  # s of robot time: at most this many trajectory goals a second per controller
CONNECT_TIMEOUT = 20.0  # s to find the sensors and action servers
FRAME_TIMEOUT = 5.0  # s to wait for a camera frame


class RobotStopped(BaseException):
    """The robot was stopped for safety (a stale sensor, a refused confirmation, lost contact).

    A BaseException, as KeyboardInterrupt is: it ends the task wherever it is raised, and no
    `except Exception` in the mind (which retries what it can) may take it for a failed step."""


class RosFetchPort:
    def __init__(self, confirm=None, dry_run: bool = False, node: str = "breakfast_mind", out=None):
        import rospy

        self._rospy = rospy
        self.dry_run = bool(dry_run)
        self._confirm = confirm
        self._confirmed = confirm is None
        self._out = out or sys.stdout
        self._dry_lines: dict[str, int] = {}
        self._lock = threading.Lock()
        self._fault: str | None = None  # why the robot was stopped for good
        self._halted = None  # (when, stale topics) while stopped for stale sensors
        self._closed = False
        self._dt = 1.0 / 120
        self._last: dict[str, float] = {}  # topic -> wall time of its latest message
        self._stamp: dict[str, float] = {}  # topic -> the robot's stamp on its latest message
        self._msg: dict[str, object] = {}
        self._scans = 0
        self._frames = 0
        self._want = (0.0, 0.0)  # the twist the mind commands (clamped)
        self._twist_sent = 0.0
        self._pending: dict[str, dict] = {}  # controller -> joint targets not yet sent
        self._sent_goal: dict[str, tuple[float, dict]] = {}  # controller -> (time, targets) of its last goal
        self._grip_goal: float | None = None
        self._camera = None  # [wanted-after stamp, {rgb, depth} by stamp] while a frame is awaited
        rospy.init_node(node, anonymous=True, disable_signals=True)
        self._connect()
        self._watchdog = threading.Thread(target=self._watch, name="ros-watchdog", daemon=True)
        self._watchdog.start()

    # -- connecting -------------------------------------------------------------------------
    def _connect(self) -> None:
        import actionlib
        import rospy
        from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
        from geometry_msgs.msg import Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, JointState, LaserScan
        from std_msgs.msg import String

        self._sim_time = bool(rospy.get_param("/use_sim_time", False))
        self._watched = [F.JOINT_STATES, F.ODOM, F.SCAN] + ([F.CLOCK] if self._sim_time else [])
        keep = lambda topic: (lambda m: self._keep(topic, m))  # noqa: E731
        self._subs = [rospy.Subscriber(F.JOINT_STATES, JointState, keep(F.JOINT_STATES), queue_size=1),
                      rospy.Subscriber(F.ODOM, Odometry, keep(F.ODOM), queue_size=1),
                      rospy.Subscriber(F.SCAN, LaserScan, keep(F.SCAN), queue_size=1),
                      rospy.Subscriber(F.RGB_INFO, CameraInfo, keep(F.RGB_INFO), queue_size=1)]
        if self._sim_time:
            self._subs.append(rospy.Subscriber(F.CLOCK, Clock, keep(F.CLOCK), queue_size=1))
        self._cmd = rospy.Publisher(F.CMD_VEL, Twist, queue_size=1)
        self._Twist = Twist
        self._side = {t: rospy.Publisher(t, String, queue_size=100, latch=(t == F.REPORT))
                      for t in (F.STAMP, F.ASK_USER, F.NARRATION, F.REPORT)}
        self._String = String
        # plain action clients: the mind streams goals and never waits on one, so it tracks none
        # (a SimpleActionClient complains of every preempted goal it no longer tracks)
        self._clients = {ns: actionlib.ActionClient(ns, FollowJointTrajectoryAction) for ns in F.TRAJECTORY_ACTIONS}
        self._clients[F.GRIPPER_ACTION] = actionlib.ActionClient(F.GRIPPER_ACTION, GripperCommandAction)
        self._handles: dict = {}  # the latest goal's handle per action
        deadline = time.monotonic() + CONNECT_TIMEOUT
        for ns, client in self._clients.items():
            if not client.wait_for_server(rospy.Duration(max(0.1, deadline - time.monotonic()))):
                raise RobotStopped(f"no action server {ns} at {rospy.get_master().target._ServerProxy__host} "
                                   "(is the robot's driver running?)")
        wanted = [F.JOINT_STATES, F.ODOM, F.SCAN] + ([F.CLOCK] if self._sim_time else [])
        while time.monotonic() < deadline:
            with self._lock:
                missing = [t for t in wanted if t not in self._msg]
            if not missing:
                break
            time.sleep(0.02)
        else:
            raise RobotStopped(f"no messages on {', '.join(missing)} within {CONNECT_TIMEOUT:.0f} s")
        self._limits = self._read_limits(rospy.get_param("/robot_description", ""))
        self._t_step = self.sim_time

    def _read_limits(self, urdf: str) -> dict:
        import xml.etree.ElementTree as ET

        # a Fetch's base has wheels, not the planar joints the mind's self-model moves on: unbounded
        limits = {n: (-1e4, 1e4) for n in ("base_x", "base_y", "base_theta")}
        if urdf:
            for j in ET.fromstring(urdf).iter("joint"):
                lim = j.find("limit")
                mind = F.MIND_NAMES.get(j.get("name"), j.get("name"))
                if mind is not None and lim is not None:
                    limits[mind] = (float(lim.get("lower", "0")), float(lim.get("upper", "0")))
        return limits

    def _keep(self, topic: str, msg) -> None:
        stamp = msg.clock if topic == F.CLOCK else getattr(getattr(msg, "header", None), "stamp", None)
        with self._lock:
            self._msg[topic] = msg
            self._last[topic] = time.monotonic()
            if stamp is not None:
                self._stamp[topic] = stamp.to_sec()
        cam = self._camera
        if cam is not None and topic in (F.RGB, F.DEPTH):
            cam[1].setdefault(msg.header.stamp.to_nsec(), {})[topic] = msg

    # -- safety --------------------------------------------------------------------------------
    def _stale(self) -> list[str]:
        now = time.monotonic()
        with self._lock:
            return [t for t in self._watched if now - self._last.get(t, now) > STALE_AFTER]

    def _newer_than(self, mark: float) -> bool:
        """Every watched topic has sent a message the robot stamped after `mark` (one delivered
        late from before the halt is not a sign of life)."""
        with self._lock:
            return all(self._stamp.get(t, 0.0) > mark for t in self._watched)

    def _watch(self) -> None:
        while not self._closed:
            time.sleep(WATCHDOG_PERIOD)
            try:
                self._watch_once()
            except Exception as exc:
                if self._closed or self._rospy.is_shutdown():
                    return  # the node went down under a publish (Ctrl-C, close): nothing left to guard
                self._fault = f"the safety watchdog failed ({type(exc).__name__}: {exc})"  # the mind stops next call
                try:
                    self._stop_all()
                except Exception:
                    pass
                return

    def _watch_once(self) -> None:
        """One check: a stale sensor halts the robot; a moving base gets its twist again."""
        stale = self._stale()
        if stale and self._halted is None and self._fault is None:
            with self._lock:  # the robot's latest time: it resumes on messages newer than that
                mark = max(self._stamp.values(), default=0.0)
            self._halted = (time.monotonic(), stale, mark)
            self._stop_all()
        elif (self._halted is None and self._fault is None and self._want != (0.0, 0.0)
              and time.monotonic() - self._twist_sent > TWIST_PERIOD):
            self._send_twist(*self._want)

    def _stop_all(self) -> None:
        """A zero twist and the joint goals cancelled (the gripper keeps its grip: letting go of
        what it holds is not safer)."""
        if self.dry_run or not self._confirmed:
            return
        for _ in range(3):  # a zero twist is cheap; three make sure one arrives
            self._cmd.publish(self._Twist())
        self._twist_sent = time.monotonic()
        for ns in F.TRAJECTORY_ACTIONS:
            try:
                self._clients[ns].cancel_all_goals()
            except Exception:  # a lost connection: the twist above is what matters
                pass

    def _check(self) -> None:
        """Before anything the mind does: a halted robot waits for its sensors (RESUME_WITHIN),
        then carries on where it was, or is stopped for good (RobotStopped)."""
        if self._fault is not None:
            raise RobotStopped(self._fault)
        if self._rospy.is_shutdown():
            raise RobotStopped("the ROS node was shut down")
        if self._halted is None:
            return
        since, stale, mark = self._halted
        while self._stale() or not self._newer_than(mark):
            if time.monotonic() - since > STALE_AFTER + RESUME_WITHIN:
                silent = self._stale() or stale  # what is silent now (the first to go may have been one)
                self._fault = (f"no {', '.join(silent)} for {STALE_AFTER + RESUME_WITHIN:.1f} s (the base was "
                               f"stopped {STALE_AFTER} s after the last message)")
                raise RobotStopped(self._fault)
            time.sleep(0.01)
        self._halted = None  # the sensors are back: what was moving moves on
        if not self.dry_run and self._confirmed:
            if self._want != (0.0, 0.0):
                self._send_twist(*self._want)
            for ns, (_, q) in list(self._sent_goal.items()):
                self._pending.setdefault(ns, {}).update(q)
                self._sent_goal.pop(ns)

    def _go(self, what: str) -> bool:
        """Whether to send a command now: confirmed once before the first; in a dry run, print it."""
        self._check()
        if self.dry_run:
            n = self._dry_lines.get(what.split(" ", 1)[0], 0)
            self._dry_lines[what.split(" ", 1)[0]] = n + 1
            if n < 3:
                print(f"would send {what}", file=self._out)
            return False
        if not self._confirmed:
            if not self._confirm():
                self._fault = "the first motion was not confirmed: nothing was sent"
                raise RobotStopped(self._fault)
            self._confirmed = True
        return True

    # -- clock -----------------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        if self._sim_time:
            with self._lock:
                return self._msg[F.CLOCK].clock.to_sec()
        return time.monotonic()

    @property
    def dt(self) -> float:
        return self._dt

    def set_time_step(self, dt: float) -> None:
        """The mind's control tick: a real robot's physics is not the mind's to set."""
        self._dt = float(dt)

    def step(self, steps: int = 1) -> None:
        """Let `steps` control ticks of the robot's time pass (sending what is due meanwhile)."""
        until = max(self._t_step, self.sim_time - self._dt) + max(1, int(steps)) * self._dt
        while True:
            self._check()
            self._flush(due_only=True)
            now = self.sim_time
            if now + 1e-9 >= until:
                break
            time.sleep(min(0.002, max(until - now, 0.0)))
        self._t_step = until

    def compute_seconds(self) -> float:
        return 0.0  # the robot's own computers are not ours to measure

    # -- motors ---------------------------------------------------------------------------------
    def set_joint_targets(self, values: dict) -> None:
        for name, v in values.items():
            ns = next((ns for ns, joints in F.TRAJECTORY_ACTIONS.items() if name in joints), None)
            if ns is None:
                raise ValueError(f"{name} is not a position-servoed joint")
            self._pending.setdefault(ns, {})[name] = float(v)

    def _flush(self, due_only: bool = False) -> None:
        for ns in list(self._pending):
            last = self._sent_goal.get(ns)
            if due_only and last is not None and self.sim_time - last[0] < GOAL_PERIOD:
                continue
            self._send_trajectory(ns, self._pending.pop(ns))

    def _send_trajectory(self, ns: str, targets: dict) -> None:
        import rospy
        from control_msgs.msg import FollowJointTrajectoryGoal
        from trajectory_msgs.msg import JointTrajectoryPoint

        joints = F.TRAJECTORY_ACTIONS[ns]
        now = self.sim_time
        last_t, last_q = self._sent_goal.get(ns, (now, None))
        start = dict(last_q or {}) or self.encoders(joints)
        goal_q = {**start, **targets}
        # the point is reached no sooner than the slowest joint's speed limit allows
        need = max(abs(goal_q[j] - start.get(j, goal_q[j])) / MAX_JOINT_SPEED[j] for j in joints)
        duration = max(need, min(now - last_t, 0.5), self._dt)
        self._sent_goal[ns] = (now, goal_q)
        if not self._go(f"{ns} goal {json.dumps({j: round(goal_q[j], 3) for j in joints})} in {duration:.2f} s"):
            return
        goal = FollowJointTrajectoryGoal()
        goal.trajectory.joint_names = [F.JOINT_NAMES[j] for j in joints]
        goal.trajectory.points = [JointTrajectoryPoint(positions=[goal_q[j] for j in joints],
                                                       time_from_start=rospy.Duration.from_sec(duration))]
        self._handles[ns] = self._clients[ns].send_goal(goal)

    def command_base(self, v: float, w: float) -> None:
        v = max(-MAX_LINEAR, min(MAX_LINEAR, float(v)))
        w = max(-MAX_ANGULAR, min(MAX_ANGULAR, float(w)))
        if (v, w) == self._want:
            return
        if not self._go(f"{F.CMD_VEL} twist linear.x={v:.3f} angular.z={w:.3f}"):
            return
        self._want = (v, w)
        self._send_twist(v, w)

    def _send_twist(self, v: float, w: float) -> None:
        t = self._Twist()
        t.linear.x, t.angular.z = v, w
        self._twist_sent = time.monotonic()
        self._cmd.publish(t)

    def gripper_command(self, target: float, force: float, max_velocity: float = 0.1) -> None:
        self._grip_goal = 2 * float(target)
        self._send_gripper(2 * float(target), min(float(force), MAX_GRIP_EFFORT))

    def gripper_relax(self) -> None:
        self._grip_goal = None
        self._send_gripper(self.gripper_state()["position"], F.RELAX_EFFORT / 2)

    def _send_gripper(self, gap: float, effort: float) -> None:
        from control_msgs.msg import GripperCommandGoal

        if not self._go(f"{F.GRIPPER_ACTION} goal position={gap:.3f} max_effort={effort:.1f}"):
            return
        goal = GripperCommandGoal()
        goal.command.position, goal.command.max_effort = gap, effort
        self._handles[F.GRIPPER_ACTION] = self._clients[F.GRIPPER_ACTION].send_goal(goal)

    # -- sensors -----------------------------------------------------------------------------
    def _latest(self, topic: str):
        self._check()
        with self._lock:
            return self._msg[topic]

    def encoders(self, names) -> dict:
        names = sensed_joints(names)
        js = self._latest(F.JOINT_STATES)
        pos = dict(zip(js.name, js.position))
        return {n: float(pos[F.JOINT_NAMES[n]]) for n in names}

    def gripper_state(self) -> dict:
        js = self._latest(F.JOINT_STATES)
        idx = {n: i for i, n in enumerate(js.name)}
        fingers = [idx[F.JOINT_NAMES[f]] for f in ("l_finger", "r_finger")]
        gap = sum(js.position[i] for i in fingers)
        speed = max(abs(js.velocity[i]) for i in fingers) if js.velocity else 0.0
        effort = sum(abs(js.effort[i]) for i in fingers) / 2 if js.effort else 0.0
        return gripper_state_of(gap, speed, effort, self._grip_goal)

    def gripper_width(self) -> float:
        return self.gripper_state()["position"]

    def joint_limits(self, names) -> dict:
        missing = [n for n in names if n not in self._limits]
        if missing:
            raise NoSuchSensor(f"/robot_description gives no limits for {', '.join(missing)}")
        return {n: self._limits[n] for n in names}

    def odometry(self) -> tuple:
        o = self._latest(F.ODOM).pose.pose
        q = o.orientation
        yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
        return (float(o.position.x), float(o.position.y), float(yaw))

    def laser_scan(self, beams=None):
        s = self._latest(F.SCAN)
        self._scans += 1
        ranges = np.asarray(s.ranges, dtype=float)
        ranges = np.where(np.isfinite(ranges), ranges, s.range_max)  # no return reads as the range's end
        if beams is None:
            return ranges
        out = np.full(len(ranges), np.nan)
        keep = np.asarray(beams, dtype=np.int64)
        out[keep] = ranges[keep]
        return out

    def camera_frame(self, mode: str = "vga"):
        """One RGB-D frame taken after this call, as a Fetch's head camera streams it (VGA);
        "qvga" is the same frame binned 2x2 (colour averaged, depth every other pixel)."""
        import rospy
        from sensor_msgs.msg import Image

        from breakfast_cli.body.camera import Frame, Intrinsics

        if mode not in ("vga", "qvga"):
            raise ValueError(f"unknown camera mode '{mode}' (modes: vga, qvga)")
        self._check()
        after = int(self.sim_time * 1e9) if self._sim_time else 0
        self._camera = cam = [after, {}]
        subs = [rospy.Subscriber(t, Image, lambda m, t=t: self._keep(t, m), queue_size=2) for t in (F.RGB, F.DEPTH)]
        try:
            deadline = time.monotonic() + FRAME_TIMEOUT
            pair = None
            while pair is None:
                self._check()
                if time.monotonic() > deadline:
                    raise RobotStopped(f"no camera frame on {F.RGB} within {FRAME_TIMEOUT:.0f} s")
                time.sleep(0.005)
                for stamp, got in sorted(cam[1].items()):
                    if len(got) == 2 and stamp >= cam[0]:
                        pair = got
                        break
        finally:
            self._camera = None
            for s in subs:
                s.unregister()
        rgb_msg, depth_msg = pair[F.RGB], pair[F.DEPTH]
        h, w = rgb_msg.height, rgb_msg.width
        rgb = np.frombuffer(rgb_msg.data, dtype=np.uint8).reshape(h, w, 3)
        depth = np.frombuffer(depth_msg.data, dtype="<f4").reshape(h, w).astype(np.float32)
        depth = np.where(np.isfinite(depth), depth, 0.0).astype(np.float32)
        info = self._msg.get(F.RGB_INFO)
        fx, fy = (info.K[0], info.K[4]) if info is not None else (554.25, 554.25)
        if mode == "qvga":
            rgb = rgb.reshape(h // 2, 2, w // 2, 2, 3).mean(axis=(1, 3)).round().astype(np.uint8)
            depth = np.ascontiguousarray(depth[::2, ::2])
            h, w, fx, fy = h // 2, w // 2, fx / 2, fy / 2
        self._frames += 1
        # the frame's number is the mind's own; a scorer learns which image it was by its stamp
        self._say(F.STAMP, {"tag": f"frame:{self._frames}", "image": rgb_msg.header.stamp.to_nsec()})
        return Frame(rgb=np.array(rgb), depth=depth, pose=None, intrinsics=Intrinsics(w, h, float(fx), float(fy)),
                     index=self._frames)

    def mocap_pose(self) -> tuple:
        raise NoSuchSensor("only the ideal robot has a motion-capture pose")

    # -- one way ------------------------------------------------------------------------------
    def _say(self, topic: str, doc: dict) -> None:
        if not self.dry_run:
            self._side[topic].publish(self._String(data=json.dumps(doc)))

    def stamp(self, tag: str) -> None:
        self._say(F.STAMP, {"tag": str(tag), "time": self.sim_time})

    def ask_user(self, item: str, slot) -> None:
        print(f"please bring the {item} to the dining table" + (f" (place {slot})" if slot is not None else ""),
              file=sys.stderr)
        self._say(F.ASK_USER, {"item": str(item), "slot": None if slot is None else int(slot)})

    def publish(self, topic: str, data) -> None:
        if topic == "narration":
            self._say(F.NARRATION, {"text": str(data.get("text", ""))})

    def publish_report(self, doc: dict) -> None:
        self._say(F.REPORT, doc)

    @property
    def scans(self) -> int:
        return self._scans

    def close(self) -> None:
        if self._closed:
            return
        try:
            self._stop_all()
            time.sleep(0.05)  # let the zero twist and the cancels leave before the node goes
        finally:
            self._closed = True
            self._rospy.signal_shutdown("the mind closed its port")
