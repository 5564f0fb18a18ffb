"""The robot's body in a built world and the Hardware its driver serves (world side).

    body, hw, log, flaws = build_hardware(world, "realistic", seed, robot_seed, observers=())
    told = told_start(start, "realistic", seed)   # where a person tells the robot it starts

Used by the world's driver process (breakfast_cli.world.process) and, for the callers that
still hold both sides in one process, by breakfast_cli.sessions.episode.
"""

from __future__ import annotations


def build_hardware(world, robot: str, seed: int, robot_seed: int, observers=(), start=None):
    """The robot's body in the world, and the Hardware its driver serves to the mind
    (``observers``: a video, a GUI, a recording, handed what the robot senses and says)."""
    import numpy as np

    from breakfast_cli.world.body import RobotBody
    from breakfast_cli.world.flaws import RobotFlaws
    from breakfast_cli.world.hardware import Hardware
    from breakfast_cli.world.truth_log import TruthLog
    from breakfast_cli.world.user import User

    realistic = robot == "realistic"
    flaws = RobotFlaws.from_seed(robot_seed) if realistic else RobotFlaws.none()
    body = RobotBody(world.client, start=world.scene.robot_start if start is None else start, flaws=flaws)
    body.sleeper = world.sleep_far_from(body.body)
    log = TruthLog(world, body)
    laser = odometry = None
    if realistic:
        from breakfast_cli.world.laser import FETCH_LASER
        from breakfast_cli.world.odometry import FETCH_SLIP, WheelOdometry

        # the noise belongs to this run; the systematic range error to this robot (its flaws)
        laser = (FETCH_LASER, np.random.default_rng([seed, 0x1A5E]), flaws.laser_range_bias)
        # the wheels' systematic errors belong to the robot (its seed); the slip to this run
        odometry = WheelOdometry(body.true_base_pose(), FETCH_SLIP, np.random.default_rng([robot_seed, 0x0D0]),
                                 slip_rng=np.random.default_rng([seed, 0x0D0]))
    hw = Hardware(body, world.scene, seed=seed, laser=laser, odometry=odometry, mocap=not realistic, truth_log=log,
                  observers=observers, user=User(world))
    return body, hw, log, flaws


def told_start(start, robot: str, seed: int):
    """The start pose the robot is told: the ideal robot exactly; the realistic robot as a
    person gives it by hand (breakfast_cli.world.user.pose_by_hand)."""
    from breakfast_cli.world.user import pose_by_hand

    return tuple(start) if robot == "ideal" else pose_by_hand(start, seed)
