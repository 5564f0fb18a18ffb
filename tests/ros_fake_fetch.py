"""A stand-in Fetch for tests/test_ros.py: sensors on their topics, goals accepted, /cmd_vel logged.

    python tests/ros_fake_fetch.py        # SIGUSR1: /joint_states stops (the rest goes on)

It prints one line per event on stdout, with time.monotonic() (comparable across processes):
"ready T", "twist T v w" for every /cmd_vel, "joint_states-stopped T".
"""

import signal
import sys
import threading
import time

import actionlib
import rospy
from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan

from breakfast_cli.ros_driver.node import _fetch_urdf
from breakfast_cli.ros_msgs import fetch as F

out_lock = threading.Lock()


def say(*words):
    with out_lock:
        print(*words, flush=True)


def main():
    rospy.init_node("fake_fetch", disable_signals=True)
    rospy.set_param("/use_sim_time", True)
    rospy.set_param("/robot_description", _fetch_urdf())
    stop_joints = threading.Event()
    signal.signal(signal.SIGUSR1, lambda *_: stop_joints.set())
    signal.signal(signal.SIGTERM, lambda *_: rospy.signal_shutdown("stop"))
    pubs = {t: rospy.Publisher(t, cls, queue_size=4) for t, cls in
            ((F.CLOCK, Clock), (F.JOINT_STATES, JointState), (F.ODOM, Odometry), (F.SCAN, LaserScan))}
    rospy.Subscriber(F.CMD_VEL, Twist, lambda m: say("twist", time.monotonic(), m.linear.x, m.angular.z))
    servers = []
    for ns, action in list(zip(F.TRAJECTORY_ACTIONS, [FollowJointTrajectoryAction] * 3)) + [
            (F.GRIPPER_ACTION, GripperCommandAction)]:
        s = actionlib.ActionServer(ns, action, lambda gh: (gh.set_accepted(), gh.set_succeeded()), lambda gh: None,
                                   auto_start=False)
        s.start()
        servers.append(s)
    names = list(F.JOINT_NAMES.values())
    t0, k, told = time.monotonic(), 0, False
    say("ready", t0)
    while not rospy.is_shutdown():
        sim = rospy.Time.from_sec(time.monotonic() - t0)
        pubs[F.CLOCK].publish(Clock(clock=sim))
        if not stop_joints.is_set():
            js = JointState(name=names, position=[0.3 if "torso" in n else 0.0 for n in names],
                            velocity=[0.0] * len(names), effort=[0.0] * len(names))
            js.header.stamp = sim
            pubs[F.JOINT_STATES].publish(js)
        elif not told:
            say("joint_states-stopped", time.monotonic())
            told = True
        if k % 2 == 0:
            o = Odometry()
            o.header.stamp, o.pose.pose.orientation.w = sim, 1.0
            pubs[F.ODOM].publish(o)
        if k % 8 == 0:
            s = LaserScan(angle_min=-1.9, angle_max=1.9, angle_increment=3.8 / 660, range_min=0.05, range_max=25.0,
                          ranges=[2.0] * 661)
            s.header.stamp = sim
            pubs[F.SCAN].publish(s)
        k += 1
        time.sleep(1 / 120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
