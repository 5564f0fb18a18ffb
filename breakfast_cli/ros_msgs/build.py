"""Make Debian's ROS 1 Python packages visible to this virtualenv and generate control_msgs.

    python -m breakfast_cli.ros_msgs.build [--apt]  # `make install` runs it with --apt: the Debian
                                                    # packages installed first when missing (as root)

Debian packages ROS 1 (rospy, actionlib, the common message packages) for its own Python
3.11 in /usr/lib/python3/dist-packages; the venv's Python is the same minor version, so the
pure-Python modules work from it.  Rather than putting that whole directory on the venv's
path (Debian's numpy, yaml and the rest would come along), this links only the ROS modules
into <venv>/ros/debian and names that directory in a .pth file.

control_msgs (FollowJointTrajectory, GripperCommand), which Debian does not package, is
written here from its documented fields (control_msgs/) and generated with Debian's genpy
into <venv>/ros/gen: an .action file is expanded into its seven messages as actionlib's
genaction does (Goal, Result, Feedback, and the Action* wrappers with header, goal id and
status), so the classes and their md5 sums are the ones a real Fetch's controllers speak.
"""

from __future__ import annotations

import os
import shutil
import site
import sys
from pathlib import Path

DEBIAN = Path("/usr/lib/python3/dist-packages")
SHARE = Path("/usr/share")
# the modules rospy, actionlib and the message packages import, and the graph tools
MODULES = ("rospy", "rosgraph", "roslib", "rospkg", "genpy", "genmsg", "actionlib", "actionlib_msgs", "std_msgs",
           "sensor_msgs", "nav_msgs", "geometry_msgs", "trajectory_msgs", "rosgraph_msgs", "rostopic", "rosnode",
           "rosservice", "rosmaster", "roscpp", "catkin", "catkin_pkg", "dateutil", "netifaces", "defusedxml")
# the Debian packages (apt-get install ...) that provide them; the Makefile installs these
DEBIAN_PACKAGES = ("ros-core", "python3-rospy", "python3-actionlib", "python3-actionlib-msgs", "python3-std-msgs",
                   "python3-sensor-msgs", "python3-nav-msgs", "python3-geometry-msgs", "python3-trajectory-msgs",
                   "python3-rosgraph-msgs", "python3-rostopic", "python3-rosnode", "python3-genpy",
                   "python3-genmsg", "ros-message-generation", "ros-std-msgs", "ros-actionlib-msgs",
                   "ros-trajectory-msgs", "ros-geometry-msgs")
HERE = Path(__file__).resolve().parent
PTH = "breakfast-ros.pth"


def ros_dir(prefix: str | None = None) -> Path:
    return Path(prefix or sys.prefix) / "ros"


def expand_action(name: str, text: str) -> dict[str, str]:
    """An .action's three sections as the seven .msg texts actionlib's genaction writes."""
    parts = [p.strip("\n") + "\n" for p in text.split("\n---")]
    if len(parts) != 3:
        raise ValueError(f"{name}.action: expected goal --- result --- feedback")
    goal, result, feedback = (p.split("\n", 1)[1] if p.startswith("-") else p for p in parts)
    return {
        f"{name}Goal": goal,
        f"{name}Result": result,
        f"{name}Feedback": feedback,
        f"{name}ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{name}Goal goal\n",
        f"{name}ActionResult": f"Header header\nactionlib_msgs/GoalStatus status\n{name}Result result\n",
        f"{name}ActionFeedback": f"Header header\nactionlib_msgs/GoalStatus status\n{name}Feedback feedback\n",
        f"{name}Action": (f"{name}ActionGoal action_goal\n{name}ActionResult action_result\n"
                          f"{name}ActionFeedback action_feedback\n"),
    }


def link_debian(target: Path) -> list[str]:
    """Symbolic links to Debian's ROS modules in `target`; returns the ones that are missing."""
    target.mkdir(parents=True, exist_ok=True)
    missing = []
    for mod in MODULES:
        src = DEBIAN / mod
        if not src.exists():
            src = DEBIAN / f"{mod}.py"
        link = target / src.name
        if link.is_symlink() or link.exists():
            link.unlink()
        if src.exists():
            link.symlink_to(src)
        else:
            missing.append(mod)
    return missing


def generate_control_msgs(out: Path) -> None:
    """control_msgs' classes into out/control_msgs/msg (genpy, Debian's message search path)."""
    sys.path.insert(0, str(out.parent / "debian"))
    from genpy.generator import MsgGenerator

    tmp = out / "_msg"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    names = []
    for f in sorted((HERE / "control_msgs" / "msg").glob("*.msg")):
        shutil.copyfile(f, tmp / f.name)
        names.append(f.stem)
    for f in sorted((HERE / "control_msgs" / "action").glob("*.action")):
        for msg, text in expand_action(f.stem, f.read_text()).items():
            (tmp / f"{msg}.msg").write_text(text)
            names.append(msg)
    pkg = out / "control_msgs"
    shutil.rmtree(pkg, ignore_errors=True)
    (pkg / "msg").mkdir(parents=True)
    search = {"control_msgs": [str(tmp)]}
    for dep in ("std_msgs", "actionlib_msgs", "trajectory_msgs", "geometry_msgs"):
        search[dep] = [str(SHARE / dep / "msg")]
    files = [str(tmp / f"{n}.msg") for n in names]
    rc = MsgGenerator().generate_messages("control_msgs", files, str(pkg / "msg"), search)
    if rc:
        raise RuntimeError(f"genpy failed on control_msgs (exit {rc})")
    (pkg / "__init__.py").write_text("")
    (pkg / "msg" / "__init__.py").write_text("".join(f"from ._{n} import *\n" for n in sorted(names)))
    shutil.rmtree(tmp)


def missing_debs() -> list[str]:
    import subprocess

    if not shutil.which("dpkg-query"):
        return list(DEBIAN_PACKAGES)
    out = subprocess.run(["dpkg-query", "-W", "-f=${Package} ${Status}\n", *DEBIAN_PACKAGES], capture_output=True,
                         text=True).stdout
    installed = {line.split()[0] for line in out.splitlines() if line.endswith("install ok installed")}
    return [p for p in DEBIAN_PACKAGES if p not in installed]


def install_debs() -> None:
    """apt-get install the ROS packages that are missing, when this runs as root (CI does)."""
    import subprocess

    missing = missing_debs()
    if not missing:
        return
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        print(f"ROS 1 is missing ({len(missing)} Debian packages); as root: apt-get install {' '.join(missing)}")
        return
    print(f"installing ROS 1 from Debian: {' '.join(missing)}")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    subprocess.run(["apt-get", "update", "-qq"], check=True, env=env)
    subprocess.run(["apt-get", "install", "-y", "-qq", "--no-install-recommends", *missing], check=True, env=env,
                   stdout=subprocess.DEVNULL)


def main(argv=None) -> int:
    if "--apt" in (argv or []):
        install_debs()
    if not (DEBIAN / "rospy").is_dir():
        print("ROS 1 is not installed: the --ros commands and tests are off "
              f"(apt-get install {' '.join(DEBIAN_PACKAGES)})")
        return 0
    root = ros_dir()
    missing = link_debian(root / "debian")
    absent = [m for m in missing if m not in ("netifaces", "defusedxml", "catkin_pkg", "dateutil", "rosmaster")]
    if absent:
        print(f"ROS 1 is incomplete (no {', '.join(absent)}): apt-get install {' '.join(DEBIAN_PACKAGES)}")
        return 1
    generate_control_msgs(root / "gen")
    # after the venv's own site-packages, so nothing of Debian's shadows what the venv installed
    sp = Path(site.getsitepackages()[0])
    (sp / PTH).write_text(f"{root / 'debian'}\n{root / 'gen'}\n")
    print(f"ROS 1 from Debian linked into {root} ({sp / PTH})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
