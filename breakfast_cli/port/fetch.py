"""FetchPort: a Fetch's sensors and motors as the robot's mind may use them, and nothing else.

    port = FetchPort(channel_end)            # made by breakfast_cli.world.driver.serve_hardware
    port.sim_time, port.dt, port.step(n), port.set_time_step(dt), port.compute_seconds()  # clock
    port.step_later(n)        # a step that rides with the next request (an arm's stream of targets)
    port.set_joint_targets({...}), port.command_base(v, w)          # arm/torso/head; base velocity
    port.gripper_command(target, force), port.gripper_relax()       # the gripper action's goal
    port.encoders(names)      # arm, torso, head and finger joints only (a Fetch has no base encoder)
    port.gripper_state()      # {"position", "effort", "stalled", "reached_goal"}
    port.joint_limits(names), port.odometry(), port.laser_scan(beams=None), port.camera_frame(mode)
    port.mocap_pose()         # the ideal robot only (a motion-capture room); else NoSuchSensor
    port.stamp(tag)           # mark a moment for the scorer; nothing comes back
    port.ask_user(item, slot) # ask the person to bring what the robot cannot grasp
    port.publish(topic, data) # plain data out to whoever records (a video, a GUI): one way

Every value that comes back is plain data (floats, tuples, dicts, numpy arrays, a camera
Frame with no pose).  The port holds only its end of the channel and a few cached readings
(the clock, the odometry and the ideal robot's motion-capture pose, which change only when the
world steps and come back with each step),
so nothing reachable from the mind is a world object.  Motor commands and one-way messages
are queued and ride with the next request: the world applies them in order before it answers,
so the physics sees exactly the calls a direct connection would make.
"""

from __future__ import annotations

from breakfast_cli.port.channel import RemoteError

# The joints a Fetch reports on /joint_states that its mind may read: arm, torso, head, gripper.
ARM = ("shoulder_pan", "shoulder_lift", "upperarm_roll", "elbow_flex", "forearm_roll", "wrist_flex", "wrist_roll")
SENSED = ARM + ("torso_lift", "head_pan", "head_tilt", "l_finger", "r_finger")

# The gripper action's stall rule, as ros_controllers' gripper_action_controller states it: a
# gripper off its goal by more than goal_tolerance (0.01 m of the gap, its default) and not
# moving is stalled.  Its default stall_velocity_threshold is 0.001 m/s; a held object's
# simulated contacts creep at up to a few mm/s while the arm swings it, and a closing finger
# moves at 0.1 m/s (the command's max_velocity), so "not moving" here is under 0.01 m/s.
# "effort" is the fingers' mean motor force, N.
STALL_VELOCITY, GOAL_TOLERANCE = 0.01, 0.01


def gripper_state_of(gap: float, speed: float, effort: float, goal_gap: float | None) -> dict:
    """The gripper action's feedback from the fingers' gap (m), fastest finger speed (m/s) and
    effort (N), against the gap the last goal asked for (None: no goal, the fingers slack)."""
    off = abs(gap - goal_gap) if goal_gap is not None else 0.0
    return {"position": float(gap), "effort": float(effort),
            "stalled": bool(goal_gap is not None and off > GOAL_TOLERANCE and speed < STALL_VELOCITY),
            "reached_goal": bool(goal_gap is not None and off <= GOAL_TOLERANCE)}


class NoSuchSensor(RuntimeError):
    pass


def sensed_joints(names) -> tuple:
    """The joint names asked for, if a Fetch has an encoder on each (else NoSuchSensor)."""
    names = tuple(names)
    unknown = [n for n in names if n not in SENSED]
    if unknown:
        raise NoSuchSensor(f"no encoder on {', '.join(unknown)} (a Fetch reports arm, torso, head and "
                           "gripper joints)")
    return names


_ERRORS = {"NoSuchSensor": NoSuchSensor, "ValueError": ValueError, "KeyError": KeyError}


class FetchPort:
    __slots__ = ("_ch", "_queue", "_time", "_dt", "_odom", "_mocap", "_enc")

    def __init__(self, channel_end):
        self._ch = channel_end
        self._queue: list = []
        self._enc = None  # the encoders as the last step left them, until anything is sent after it
        self._time, self._dt, self._odom, self._mocap = self._call("hello")

    # -- the channel ---------------------------------------------------------------------
    def _call(self, op: str, *args):
        batch, self._queue = self._queue + [(op, args)], []
        self._enc = None
        try:
            return self._ch.call(batch)
        except RemoteError as e:
            raise _ERRORS.get(e.kind, RuntimeError)(str(e)) from None

    def _send(self, op: str, *args) -> None:
        self._queue.append((op, args))
        self._enc = None  # a command (a head target moves the play's side) or a step: read anew

    def close(self) -> None:
        if self._queue:
            self._call("flush")
        self._ch.close()

    # -- clock ---------------------------------------------------------------------------
    @property
    def sim_time(self) -> float:
        return self._time

    @property
    def dt(self) -> float:
        return self._dt

    def set_time_step(self, dt: float) -> None:
        self._dt = self._call("set_time_step", float(dt))

    def step(self, steps: int = 1) -> None:
        self._time, self._odom, self._mocap, enc = self._call("step", int(steps))
        self._enc = enc

    def step_later(self, steps: int = 1) -> None:
        """Step the world with the next request, after the commands queued before it (a stream
        of targets and steps in one round trip); the clock and odometry move on at that request."""
        self._send("step", int(steps))

    def compute_seconds(self) -> float:
        """CPU seconds the hardware's server thread has spent since it started (physics,
        rendering, the laser): the hang guard's clock, and half of a setup's compute."""
        return self._call("compute_seconds")

    # -- motors --------------------------------------------------------------------------
    def set_joint_targets(self, values: dict) -> None:
        self._send("set_joint_targets", {str(k): float(v) for k, v in values.items()})

    def command_base(self, v: float, w: float) -> None:
        self._send("command_base", float(v), float(w))

    def gripper_command(self, target: float, force: float, max_velocity: float = 0.1) -> None:
        self._send("gripper_command", float(target), float(force), float(max_velocity))

    def gripper_relax(self) -> None:
        self._send("gripper_relax")

    # -- sensors -------------------------------------------------------------------------
    def encoders(self, names) -> dict:
        names = sensed_joints(names)
        if self._enc is not None:  # nothing moved or was commanded since the step that read them
            return {n: self._enc[n] for n in names}
        return self._call("encoders", names)

    def gripper_state(self) -> dict:
        return self._call("gripper_state")

    def gripper_width(self) -> float:
        return self._call("gripper_state")["position"]

    def joint_limits(self, names) -> dict:
        return self._call("joint_limits", tuple(names))

    def odometry(self) -> tuple:
        if self._odom is None:
            raise NoSuchSensor("this robot has no wheel odometry model")
        return self._odom

    def laser_scan(self, beams=None):
        """The planar scan's ranges (m); with `beams` (indices) only those beams are measured and
        the rest are NaN (a localiser reading 30 beams need not pay for 661)."""
        return self._call("laser_scan", None if beams is None else tuple(int(b) for b in beams))

    def camera_frame(self, mode: str = "vga"):
        return self._call("camera_frame", str(mode))

    def mocap_pose(self) -> tuple:
        """The ideal robot's motion-capture pose, as of the last step (nothing moves between steps)."""
        if self._mocap is None:
            raise NoSuchSensor("only the ideal robot has a motion-capture pose")
        return self._mocap

    # -- one-way ---------------------------------------------------------------------------
    def stamp(self, tag: str) -> None:
        self._send("stamp", str(tag))

    def ask_user(self, item: str, slot) -> None:
        self._call("ask_user", str(item), None if slot is None else int(slot))

    def publish(self, topic: str, data) -> None:
        self._send("publish", str(topic), data)

    @property
    def scans(self) -> int:
        return self._call("scans")
