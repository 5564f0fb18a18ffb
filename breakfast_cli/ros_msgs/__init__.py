"""ROS 1 for breakfast-cli: Debian's rospy and message packages, control_msgs generated here.

    from breakfast_cli.ros_msgs import require_ros
    require_ros()          # a BreakfastError naming the Debian packages when ROS 1 is missing

`make install` links Debian's ROS modules into the virtualenv and generates control_msgs
(breakfast_cli.ros_msgs.build); breakfast_cli.ros_msgs.fetch names a Fetch's interfaces.
"""

from __future__ import annotations


def ros_missing() -> str | None:
    """Why ROS 1 cannot be used from this Python (None when it can)."""
    try:
        import actionlib  # noqa: F401
        import rospy  # noqa: F401
        import sensor_msgs.msg  # noqa: F401
    except ImportError as e:
        return f"ROS 1 is not installed ({e.name} is missing)"
    try:
        import control_msgs.msg  # noqa: F401
    except ImportError:
        return "control_msgs is not generated (run `make install`, or python -m breakfast_cli.ros_msgs.build)"
    return None


def require_ros() -> None:
    from breakfast_cli.errors import BreakfastError
    from breakfast_cli.ros_msgs.build import DEBIAN_PACKAGES

    why = ros_missing()
    if why is not None:
        raise BreakfastError(f"--ros needs ROS 1: {why}; install Debian's packages (apt-get install "
                             f"{' '.join(DEBIAN_PACKAGES)}), then `make install`")
