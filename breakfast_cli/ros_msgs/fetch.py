"""A Fetch's ROS interfaces, as fetch_ros names them, and the mind's names for its joints.

Both sides read this: the mind's port (breakfast_cli.port.ros_port) and the simulated
Fetch (breakfast_cli.ros_driver).  Plain data only.
"""

from __future__ import annotations

# the mind's joint names (breakfast_cli.port.fetch.SENSED) -> a Fetch's /joint_states names
JOINT_NAMES = {
    "shoulder_pan": "shoulder_pan_joint", "shoulder_lift": "shoulder_lift_joint",
    "upperarm_roll": "upperarm_roll_joint", "elbow_flex": "elbow_flex_joint", "forearm_roll": "forearm_roll_joint",
    "wrist_flex": "wrist_flex_joint", "wrist_roll": "wrist_roll_joint", "torso_lift": "torso_lift_joint",
    "head_pan": "head_pan_joint", "head_tilt": "head_tilt_joint",
    "l_finger": "l_gripper_finger_joint", "r_finger": "r_gripper_finger_joint",
}
MIND_NAMES = {v: k for k, v in JOINT_NAMES.items()}

# sensors: topic -> message type
SCAN, ODOM, JOINT_STATES, CLOCK = "/base_scan", "/odom", "/joint_states", "/clock"
RGB, DEPTH = "/head_camera/rgb/image_raw", "/head_camera/depth_registered/image_raw"
RGB_INFO, DEPTH_INFO = "/head_camera/rgb/camera_info", "/head_camera/depth_registered/camera_info"
CMD_VEL = "/cmd_vel"
TOPICS = {
    SCAN: "sensor_msgs/LaserScan", ODOM: "nav_msgs/Odometry", JOINT_STATES: "sensor_msgs/JointState",
    CLOCK: "rosgraph_msgs/Clock", RGB: "sensor_msgs/Image", DEPTH: "sensor_msgs/Image",
    RGB_INFO: "sensor_msgs/CameraInfo", DEPTH_INFO: "sensor_msgs/CameraInfo", CMD_VEL: "geometry_msgs/Twist",
}

# action servers: name -> (action type, the joints a trajectory for it names)
TRAJECTORY_ACTIONS = {
    "/arm_controller/follow_joint_trajectory": ("shoulder_pan", "shoulder_lift", "upperarm_roll", "elbow_flex",
                                                "forearm_roll", "wrist_flex", "wrist_roll"),
    "/torso_controller/follow_joint_trajectory": ("torso_lift",),
    "/head_controller/follow_joint_trajectory": ("head_pan", "head_tilt"),
}
GRIPPER_ACTION = "/gripper_controller/gripper_action"
ACTIONS = {**{name: "control_msgs/FollowJointTrajectoryAction" for name in TRAJECTORY_ACTIONS},
           GRIPPER_ACTION: "control_msgs/GripperCommandAction"}

# What this project adds beside a Fetch's own interfaces, std_msgs/String (JSON), one way from the
# mind: moments to score (the simulated Fetch logs its truth there), the person's errand (the
# simulated person brings it), what the robot says, and its report at the end (the scorer's
# input).  A real Fetch has no listener on them and loses nothing.
STAMP, ASK_USER, NARRATION, REPORT = "/breakfast/stamp", "/breakfast/ask_user", "/breakfast/narration", "/breakfast/report"

# A gripper goal with at most this effort (N) lets the fingers go slack (the port's gripper_relax)
RELAX_EFFORT = 1.0
