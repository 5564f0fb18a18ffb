"""Objects far from the robot sleep; the robot never meets a sleeping one (world side)."""

from __future__ import annotations

import math

import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped

from breakfast_cli.world.body import RobotBody  # noqa: E402
from breakfast_cli.world.world import open_world  # noqa: E402


def test_a_sleeping_object_is_woken_and_pushed_when_the_robot_comes():
    """An object on the floor ahead lies still long enough to sleep; the base drives into it
    and pushes it along (a sleeping body would act as a static one against the robot)."""
    with open_world(seed=0) as w:
        body = RobotBody(w.client, start=(0.0, 0.0, 0.0))
        body.set_time_step(1 / 120)
        body.sleeper = w.sleep_far_from(body.body)
        w.set_object_pose("milk", (1.2, 0.0, w.catalog.get("milk").size[2] / 2 + 0.002))
        body.step(4 * 120)  # 4 s: far from the robot, it settles and falls asleep
        milk = w.bodies["milk"]
        assert milk not in body.sleeper.awake
        before = w.object_pose("milk")[0]
        body.command_base(0.4, 0.0)
        body.step(int(3.0 * 120))  # 1.2 m: the base's front meets it at about 0.9 m
        body.command_base(0.0, 0.0)
        body.step(60)
        after = w.object_pose("milk")[0]
        assert body.sleeper.wakes >= 1
        assert after[0] - before[0] > 0.1, (before, after)  # pushed ahead, not a wall
        x, _, _ = body.true_base_pose()
        assert x > 1.1  # and the base got there


def test_objects_far_from_the_robot_are_not_kept_awake():
    with open_world(seed=0) as w:
        body = RobotBody(w.client, start=w.scene.robot_start)
        sleeper = w.sleep_far_from(body.body)
        near = sleeper.near()
        bx, by, _ = body.true_base_pose()
        for name, b in w.bodies.items():
            (x, y, _), _ = w.object_pose(name)
            if math.hypot(x - bx, y - by) > 2.0:
                assert b not in near, name


def test_the_robot_never_sleeps():
    """Standing still for seconds among sleeping objects, it still answers its motors."""
    with open_world(seed=0) as w:
        body = RobotBody(w.client, start=(0.0, 0.0, 0.0))
        body.set_time_step(1 / 120)
        body.sleeper = w.sleep_far_from(body.body)
        body.step(6 * 120)
        body.finger_command(0.0, 40.0)
        body.step(120)
        assert body.gripper_width() < 0.01


def test_merged_steps_drive_the_base_as_single_steps_do():
    """With nothing near, the base's steps merge two by two; it ends where single steps take it."""
    ends, taken = [], []
    for sleeper in (False, True):
        with open_world(seed=0) as w:
            body = RobotBody(w.client, start=(-1.2, -1.5, 0.0))
            body.set_time_step(1 / 120)
            if sleeper:
                body.sleeper = w.sleep_far_from(body.body)
            for k in range(240):  # 4 s: speed up, turn while driving, slow down
                v = min(0.8, 0.02 * k) if k < 200 else 0.8 - 0.02 * (k - 200)
                body.command_base(v, 0.4 if 60 <= k < 120 else 0.0)
                body.step(2)
            body.command_base(0.0, 0.0)
            body.step(2)
            ends.append(body.true_base_pose())
            taken.append(body.physics_steps)
            if sleeper:
                assert not body.sleeper.awake
    (x0, y0, a0), (x1, y1, a1) = ends
    assert abs(x0 - x1) < 0.003 and abs(y0 - y1) < 0.003 and abs(a0 - a1) < 0.003, ends
    assert abs(x0 - -1.2) > 2.0  # it did drive
    assert taken[0] == 482 and taken[1] < 0.6 * taken[0]  # and the steps did merge
