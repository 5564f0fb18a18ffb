"""The simulated Fetch as a ROS 1 node (breakfast_cli.ros_driver.node): the world side of `--ros`."""
