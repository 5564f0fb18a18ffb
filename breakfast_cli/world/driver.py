"""The robot's driver: serves a Hardware to the mind over a channel, as plain data.

    port = serve_hardware(hw)     # a breakfast_cli.port.FetchPort; the Hardware stays here
    ...                           # the mind uses the port
    port.close()                  # stops the server thread

The server thread's frame is the only place that holds the Hardware (and through it the
body, the truth log, the user and the observers).  Each request names one operation of an
explicit list; anything else is refused.  What goes back is copied into plain values.
"""

from __future__ import annotations

import time

from breakfast_cli.port.channel import open_channel
from breakfast_cli.port.fetch import SENSED, FetchPort

def _handler(hw):
    def odom():
        try:
            return hw.odometry()
        except Exception:
            return None

    def mocap():
        try:
            return hw.mocap_pose()
        except Exception:
            return None

    ops = {
        # the clock and the readings that change only when the world steps (the odometry, and the
        # ideal robot's motion-capture pose) come back with every step: one round trip a stretch
        "hello": lambda: (hw.sim_time, hw.dt, odom(), mocap()),
        "set_time_step": lambda dt: (hw.set_time_step(dt), hw.dt)[1],
        # ... and the joints' encoders as the step left them (a mind reads them next, mostly)
        "step": lambda n: (hw.step(n), (hw.sim_time, odom(), mocap(), hw.encoders(SENSED)))[1],
        # this server thread's own CPU seconds (it is started for this hardware alone): physics,
        # rendering, the laser and the observers, however many other threads share the process
        "compute_seconds": time.thread_time,
        "set_joint_targets": hw.set_joint_targets,
        "command_base": hw.command_base,
        "gripper_command": hw.gripper_command,
        "gripper_relax": hw.gripper_relax,
        "encoders": hw.encoders,
        "gripper_state": hw.gripper_state,
        "joint_limits": hw.joint_limits,
        "laser_scan": hw.laser_scan,
        "camera_frame": hw.camera_frame,
        "mocap_pose": hw.mocap_pose,
        "stamp": hw.stamp,
        "ask_user": hw.ask_user,
        "publish": hw.publish,
        "scans": lambda: hw.scans,
        "flush": lambda: None,
    }

    def handle(batch):
        value = None
        for op, args in batch:
            fn = ops.get(op)
            if fn is None:
                raise ValueError(f"the hardware has no operation '{op}'")
            value = fn(*args)
        return value

    return handle


def serve_hardware(hw, name: str = "hardware") -> FetchPort:
    """The mind's port onto `hw`; the Hardware is held only by the server thread."""
    return FetchPort(open_channel(_handler(hw), name=name))
