"""The Fetch-like robot: loads and stands, IK reaches over a table, the gripper lifts by friction.

A bare test world (floor, one table, one box) built here with plain PyBullet, so these
tests depend on nothing but the robot's own files.  The robot is the ideal one (a
motion-capture pose): its body in the bare world, its mind on a map with that one table.
"""

from __future__ import annotations


import numpy as np
import pytest

import pybullet as p  # noqa: E402

from breakfast_cli.house.catalog import CatalogObject  # noqa: E402
from breakfast_cli.planning.motion import (box_sampler, euclidean, interpolate_extend,  # noqa: E402
                                           plan_motion, rrt_connect)
from breakfast_cli.body.spec import ARM_JOINTS, GRIPPER_MAX, SIDE, TUCK, WORK_TORSO  # noqa: E402
from breakfast_cli.house.scene import Scene, Table  # noqa: E402
from breakfast_cli.robot import grasping as G  # noqa: E402
from breakfast_cli.robot.estimator import MocapLocaliser  # noqa: E402
from breakfast_cli.robot.robot import Robot as Mind  # noqa: E402
from breakfast_cli.world.body import RobotBody  # noqa: E402
from breakfast_cli.world.driver import serve_hardware  # noqa: E402
from breakfast_cli.world.hardware import Hardware  # noqa: E402

TABLE_TOP = 0.75
MAP = Scene(room=(10.0, 10.0), robot_start=(0.0, 0.0, 0.0), objects={}, source="bare",
            tables={"t": Table("t", "kitchen", (1.0, 0.0), (0.6, 1.2, TABLE_TOP), 0.0, (0.26, 0.0, 0.0))})


def Robot(c, start=(0.0, 0.0, 0.0), torso=WORK_TORSO, head=(0.0, 0.0)):
    body = RobotBody(c, start=start)
    body.reset(base=start, arm=TUCK, torso=torso, head=head)
    robot = Mind(serve_hardware(Hardware(body, MAP, mocap=True)), MAP, MocapLocaliser(start))
    robot.world_body = body.body  # for the test's own checks of the world
    return robot


@pytest.fixture
def bare():
    c = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    p.setTimeStep(1 / 240, physicsClientId=c)
    floor = p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[5, 5, 0.05], physicsClientId=c),
                              basePosition=[0, 0, -0.05], physicsClientId=c)
    table = p.createMultiBody(0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.6, TABLE_TOP / 2],
                                                        physicsClientId=c),
                              basePosition=[1.0, 0, TABLE_TOP / 2], physicsClientId=c)
    yield c, floor, table
    p.disconnect(physicsClientId=c)


def _box(c, size, xy, mass=0.4, friction=0.7):
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in size], physicsClientId=c)
    b = p.createMultiBody(mass, col, basePosition=[xy[0], xy[1], TABLE_TOP + size[2] / 2 + 0.001],
                          physicsClientId=c)
    p.changeDynamics(b, -1, lateralFriction=friction, physicsClientId=c)
    return b


def test_robot_loads_and_stands(bare):
    c, _, _ = bare
    robot = Robot(c, start=(0.1, -0.2, 0.3))
    robot.step(2.0)
    x, y, yaw = robot.base_pose()
    assert abs(x - 0.1) < 1e-3 and abs(y + 0.2) < 1e-3 and abs(yaw - 0.3) < 1e-3
    assert np.allclose(robot.arm_conf(), SIDE, atol=0.03)  # servos hold the arm against gravity
    assert robot.gripper_width() == pytest.approx(2 * GRIPPER_MAX, abs=2e-3)
    assert robot.sim_time == pytest.approx(2.0, abs=0.01)
    eye, forward, up = robot.camera_pose()
    assert 1.2 < eye[2] < 1.6 and abs(np.linalg.norm(forward) - 1) < 1e-6


def test_camera_pose_matches_head_model(bare):
    from breakfast_cli.body import camera
    c, _, _ = bare
    robot = Robot(c, start=(1.0, 2.0, 0.5), torso=0.2, head=(0.3, 0.6))
    a = camera.head_camera_pose((1.0, 2.0, 0.5), 0.3, 0.6, 0.2)
    b = camera.CameraPose.from_eye_forward_up(*robot.camera_pose())
    assert np.allclose(a.t, b.t, atol=1e-4) and np.allclose(a.R, b.R, atol=1e-4)


def test_ik_reaches_above_the_table(bare):
    c, _, _ = bare
    robot = Robot(c, start=(0.2, 0.0, 0.0))  # table edge at x = 0.7
    for target in [(0.8, 0.0, 0.9), (0.9, 0.15, 0.85), (1.05, -0.1, 0.95)]:
        q = robot.ik(target, G.topdown_quat(0.0), seeds=3, from_rest=True)
        assert q is not None, target
        with robot.saved_state():
            robot.set_arm_conf(q)
            assert np.linalg.norm(np.subtract(robot.tcp_pose()[0], target)) < 0.006
    assert robot.ik((2.5, 0, 0.9), G.topdown_quat(0.0)) is None  # out of reach: None, not a guess


def test_gripper_lifts_a_box_by_friction(bare):
    c, floor, table = bare
    robot = Robot(c, start=(0.26, 0.0, 0.0))
    box = _box(c, (0.07, 0.07, 0.2), (0.88, 0.02))
    robot.step(0.3)
    obj = CatalogObject("milk", "food", True, "box", (0.07, 0.07, 0.2), (1, 1, 1), 0.4)
    ps = G.PlanningScene(robot.client, robot.model.static)
    rng = np.random.default_rng(0)
    start, _ = p.getBasePositionAndOrientation(box, physicsClientId=c)
    res = G.pick(robot, ps, obj, start, None, TABLE_TOP, rng)  # the box's pose as a fixture here
    assert res.ok, res.reason
    robot.step(1.0)
    pos, _ = p.getBasePositionAndOrientation(box, physicsClientId=c)
    assert pos[2] > start[2] + 0.05  # carried up by the fingers
    assert robot.holding()
    # nothing welds it: the only constraint is the robot's own finger gear
    for k in range(p.getNumConstraints(physicsClientId=c)):
        info = p.getConstraintInfo(p.getConstraintUniqueId(k, physicsClientId=c), physicsClientId=c)
        assert info[0] == robot.world_body and info[2] == robot.world_body
    robot.open_gripper()
    robot.step(1.0)
    pos, _ = p.getBasePositionAndOrientation(box, physicsClientId=c)
    assert pos[2] < start[2]  # let go, it falls


def test_closing_on_nothing_is_not_a_grasp(bare):
    c, _, table = bare
    robot = Robot(c, start=(0.26, 0.0, 0.0))
    obj = CatalogObject("milk", "food", True, "box", (0.07, 0.07, 0.2), (1, 1, 1), 0.4)
    ps = G.PlanningScene(robot.client, robot.model.static)
    res = G.pick(robot, ps, obj, (0.88, 0.0, TABLE_TOP + 0.1), None, TABLE_TOP, np.random.default_rng(0))
    assert not res.ok and "closed on nothing" in res.reason


def test_rrt_connect_finds_a_path_around_a_wall():
    rng = np.random.default_rng(1)
    coll = lambda q: 0.4 < q[0] < 0.6 and q[1] < 0.8  # noqa: E731
    extend = interpolate_extend(0.02)
    path = plan_motion((0.1, 0.1), (0.9, 0.1), box_sampler([0, 0], [1, 1], rng), euclidean, extend, coll, rng=rng)
    assert path[0] == (0.1, 0.1) and path[-1] == (0.9, 0.1)
    for a, b in zip(path, path[1:]):
        assert not any(coll(q) for q in extend(a, b))
    blocked = lambda q: 0.4 < q[0] < 0.6  # noqa: E731
    assert rrt_connect((0.1, 0.1), (0.9, 0.1), box_sampler([0, 0], [1, 1], rng), euclidean, extend, blocked,
                       rng=rng, max_iterations=300) is None


def test_straight_path_when_free():
    rng = np.random.default_rng(0)
    path = plan_motion((0, 0, 0), (1, 1, 1), box_sampler([0] * 3, [1] * 3, rng), euclidean,
                       interpolate_extend(0.1), lambda q: False, rng=rng)
    assert path == [(0, 0, 0), (1, 1, 1)]
    assert len(ARM_JOINTS) == 7
