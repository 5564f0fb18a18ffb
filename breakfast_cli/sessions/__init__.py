"""Where a run is wired up: an episode, a calibration, a teaching look (world and mind), the mind on a
ROS robot (ros_mind.py); one command's state.  May import world, robot and everything below, never above.
"""
