"""`serve --ros` and `surprise --ros`: the robot's mind on a Fetch found at $ROS_MASTER_URI.

    execute = ros_executor(state, seed, dry_run=False, yes=False)   # serving's execute(items, steps)

The mind is the one `--sim` runs (breakfast_cli.robot.executor), on a RosFetchPort instead of
the in-process port: it cannot tell them apart.  What it reports is what it believes (it has
no ground truth): an object is delivered when it put it down at its place (or asked the
person to bring it) and noticed nothing wrong.  A simulated Fetch (breakfast ros-driver)
scores the same run against its world and prints that when it stops.

The mind works from a site (breakfast_cli.house.site: `--site DIR`, else the store's or the
household's shipped one), never the scene file.  The start pose it is told is the site's dock:
park the robot there, facing the way the site marks it, before you serve.
"""

from __future__ import annotations

import sys
import time

from breakfast_cli.base.errors import BreakfastError, TasksFailed


def check_ros_options(yes: bool, dry_run: bool) -> None:
    """Before any work: ROS importable, a master reachable, a way to confirm the first motion."""
    from breakfast_cli.ros_msgs import require_ros

    require_ros()
    if not (yes or dry_run or sys.stdin.isatty()):
        raise BreakfastError("--ros moves a robot: confirm its first motion on a terminal, or pass --yes "
                             "(--dry-run sends nothing)")
    check_master()


def check_master() -> None:
    """A ROS master answers at $ROS_MASTER_URI (else a one-line error, before any work)."""
    import socket

    import rosgraph

    uri = rosgraph.get_master_uri()
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(3.0)
    try:
        online = rosgraph.Master("/breakfast_probe", master_uri=uri).is_online()
    finally:
        socket.setdefaulttimeout(old)
    if not online:
        raise BreakfastError(f"no ROS master at {uri} (set ROS_MASTER_URI to your robot's, or start `breakfast "
                             "ros-driver` for a simulated one)")


def _confirm() -> bool:
    import rosgraph

    sys.stderr.write(f"about to move the robot at {rosgraph.get_master_uri()} (base at most 0.7 m/s): "
                     "is the way clear? [y/N] ")
    sys.stderr.flush()
    return sys.stdin.readline().strip().lower() in ("y", "yes")


def _plain(v):
    import numpy as np

    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    return v


def report_doc(report) -> dict:
    """The executor's RobotReport as plain JSON (what a scorer needs: breakfast_cli.ros_driver)."""
    objects = []
    for a in report.objects:
        objects.append({
            "item": a.item, "graspable": a.graspable, "slot": a.slot, "failed": a.failed, "user_fetch": a.user_fetch,
            "attempts": a.attempts, "recoveries": list(a.recoveries), "views": a.views, "grasp_axis": a.grasp_axis,
            "grasp_approach": a.grasp_approach, "perceived": _plain(a.perceived), "frame": a.frame,
            "tries": [{"frame": t.frame, "perceived": _plain(t.perceived), "closed_tag": t.closed_tag,
                       "release_tag": t.release_tag, "dropped": t.dropped} for t in a.tries]})
    checks = [{"tag": c["tag"], "kind": c["kind"], "base": _plain(c["base"]), "eye": _plain(c["eye"])}
              for c in report.checks]
    return {"objects": objects, "checks": checks, "log": list(report.log), "sim_seconds": report.sim_seconds,
            "wall_seconds": report.wall_seconds}


def believed_outcome(report, placed: dict, info: dict, wall: float, cpu: float) -> dict:
    """What the robot believes it did, in serve --sim's outcome shape (the truth-only fields
    pe, me, ge, pose_error_m and perceived_error_m are null: only a scorer with the world knows)."""
    objects = []
    for a in report.objects:
        delivered = a.user_fetch or (not a.failed and a.item in placed)
        objects.append({"item": a.item, "delivered": bool(delivered), "pe": None, "me": None, "ge": None,
                        "user_fetch": a.user_fetch, "pose_error_m": None, "note": a.failed, "attempts": a.attempts,
                        "perceived_error_m": None, "recoveries": list(a.recoveries), "views": a.views})
    return {"correct": all(o["delivered"] for o in objects), "objects": objects,
            "sim_seconds": round(report.sim_seconds, 2), "wall_seconds": round(wall, 2),
            "timing": {"wall_seconds": round(wall, 2), "cpu_seconds": round(cpu, 2)},
            "robot": info, "scored_by": "robot"}


def _mind(state, port, seed: int, site):
    from breakfast_cli.robot.estimator import make_localiser
    from breakfast_cli.robot.executor import Executor

    options = state.run_options
    house = site.mind_scene()
    localiser = make_localiser("realistic", house, site.dock, seed, grid=site.occupancy())
    detect = state.detector().detect
    return Executor(port, house, state.catalog, detect, localiser, seed=seed, recovery=options.recovery,
                    camera_correction=options.correction)


def _dry_run(state, port, steps, seed: int, out, site) -> dict:
    """Read every sensor once, plan the drive to the first table, print what would be sent."""
    import math

    from breakfast_cli.robot.estimator import make_localiser
    from breakfast_cli.robot.navigation import Navigator

    scene = site.mind_scene()
    enc = port.encoders(["torso_lift", "head_pan", "head_tilt"])
    scan = port.laser_scan()
    odom = port.odometry()
    frame = port.camera_frame("vga")
    grip = port.gripper_state()
    localiser = make_localiser("realistic", scene, site.dock, seed, grid=site.occupancy())
    localiser.correct_now(port)
    pose = localiser.pose()
    print(f"sensors: torso {enc['torso_lift']:.3f} m, head pan {enc['head_pan']:.2f} tilt {enc['head_tilt']:.2f} rad; "
          f"gripper gap {grip['position'] * 100:.1f} cm; odometry ({odom[0]:.2f}, {odom[1]:.2f}, {odom[2]:.2f}); "
          f"laser {len(scan)} beams, nearest {float(min(scan)):.2f} m; camera {frame.intrinsics.width}x"
          f"{frame.intrinsics.height}", file=out)
    print(f"believed pose: ({pose[0]:.2f}, {pose[1]:.2f}, {math.degrees(pose[2]):.0f} deg)", file=out)
    first = next((s for s in steps if s.action == "navigate"), None)
    legs = []
    if first is not None:
        goal = scene.tables[first.table].approach
        path = Navigator(scene).grid.plan(pose[:2], goal[:2]) or []
        heading = pose[2]
        for a, b in zip(path, path[1:]):
            h = math.atan2(b[1] - a[1], b[0] - a[0])
            turn = (h - heading + math.pi) % (2 * math.pi) - math.pi
            legs.append({"turn_deg": round(math.degrees(turn), 1), "drive_m": round(math.dist(a, b), 3)})
            heading = h
        print(f"first drive, to {first.table}: " + "; ".join(
            f"turn {leg['turn_deg']:+.0f} deg, drive {leg['drive_m']:.2f} m" for leg in legs), file=out)
        print("would send: /cmd_vel twists along it (at most 0.7 m/s, 1.5 rad/s), then FollowJointTrajectory goals "
              "to arm_controller, torso_controller and head_controller and GripperCommand goals to look and grasp",
              file=out)
    return {"dry_run": True, "believed_pose": [round(v, 3) for v in pose], "first_drive": legs,
            "sent": 0}


def ros_executor(state, seed: int, dry_run: bool = False, yes: bool = False, json_out: bool = False,
                 site_dir=None):
    """An ``execute(items, steps)`` for serving: the mind on the robot at $ROS_MASTER_URI (a dry
    run's lines go to stdout, or to stderr beside --json's document).  The mind works from the
    site (``site_dir``: an owner's map and marked tables; else the store's or the household's,
    AppState.site), told it starts at the site's dock."""
    site = state.site(site_dir, required=True)  # before ROS: a bad site is one line
    check_ros_options(yes, dry_run)

    def execute(items, steps):
        import rosgraph

        from breakfast_cli.port.ros_port import RobotStopped, RosFetchPort

        w0, c0 = time.monotonic(), time.process_time()
        out = sys.stderr if json_out else sys.stdout
        from breakfast_cli.house.resources import household_label

        info = {"kind": "realistic", "household": household_label(state.scene.source), "robot_seed": None,
                "recovery": state.run_options.recovery, "calibrated": state.run_options.calibrated,
                "over": "ros", "master": rosgraph.get_master_uri(),
                "site": {"map_source": site.map_source, "resolution": site.resolution, "tables": len(site.tables),
                         "source": str(site.source)}}
        try:
            port = RosFetchPort(confirm=None if yes else _confirm, dry_run=dry_run, out=out)
        except RobotStopped as e:
            raise TasksFailed(f"the robot at {info['master']}: {e}", []) from None
        try:
            if dry_run:
                doc = _dry_run(state, port, steps, seed, out, site)
                raise _DryRunDone(doc)
            ex = _mind(state, port, seed, site)
            try:
                report = ex.execute(steps)
            finally:
                ex.close()
            port.publish_report(report_doc(report))
            time.sleep(0.2)  # latched, but let it reach a listener before the node goes down
            return believed_outcome(report, ex.placed, info, time.monotonic() - w0, time.process_time() - c0)
        except RobotStopped as e:
            raise TasksFailed(f"the robot was stopped: {e}", []) from None
        except (TasksFailed, BreakfastError, _DryRunDone):
            raise
        except Exception as e:  # the base is stopped below; the fault is one line, not a traceback
            raise TasksFailed(f"the robot was stopped after an error in its mind: {type(e).__name__}: {e}", []) from None
        finally:
            port.close()

    return execute


class _DryRunDone(Exception):
    """A dry run ends before anything is served: serving logs no day for it."""

    def __init__(self, doc):
        super().__init__("dry run")
        self.doc = doc


def serve_dry(serve_fn):
    """Run a serving call; a dry run's end comes back as its document (no STM day logged)."""
    try:
        return serve_fn(), None
    except _DryRunDone as d:
        return None, d.doc

