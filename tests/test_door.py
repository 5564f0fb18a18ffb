"""The door between the robot's mind and the world is closed by construction.

Nothing reachable from the mind's objects (attributes, closures, bound methods, containers:
everything gc.get_referents follows, modules and classes aside) is a world object, after real
setups in both households with recovery, in a calibration run and inside the Gymnasium env.
The port answers only for a Fetch's own sensors; the gripper reports what a Fetch's gripper
action reports; the realistic robot is told its start pose with a person's error; the env's
per-step info holds only what the robot knows.
"""

from __future__ import annotations

import gc
import math
import sys
import types

import numpy as np
import pytest

from tests_support import require_extra

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped

# world-side data with no handle on anything (geometry and pixels), which the mind may hold
WORLD_DATA = {"CameraPose", "Intrinsics", "Frame"}


def _world_thing(obj) -> str | None:
    """A description of `obj` if it belongs to the world side, else None."""
    import threading

    if isinstance(obj, threading.Thread):
        return f"a thread ({obj.name})"  # the hardware server's thread holds the Hardware
    if isinstance(obj, (types.FunctionType, types.MethodType)):
        mod = getattr(obj, "__module__", "") or ""
    else:
        mod = type(obj).__module__ or ""
        if type(obj).__name__ in WORLD_DATA and mod == "breakfast_cli.world.camera":
            return None
    if mod.startswith("breakfast_cli.world") or mod in ("breakfast_cli.sessions.episode", "breakfast_cli.env.set_table"):
        return f"{type(obj).__name__} from {mod}"
    return None


def reachable_world_objects(root, limit: int = 2_000_000):
    """(world things found, ids of the objects walked) from `root` through gc.get_referents."""
    skip = {id(m.__dict__) for m in list(sys.modules.values()) if m is not None and hasattr(m, "__dict__")}
    seen, stack, found = set(), [root], []
    while stack:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, (types.ModuleType, type)) or id(obj) in skip:
            continue
        seen.add(id(obj))
        if len(seen) > limit:
            raise AssertionError("the walk did not end")
        what = _world_thing(obj)
        if what is not None:
            found.append(what)
            continue
        if isinstance(obj, (str, bytes, int, float, bool, np.ndarray)) or obj is None:
            continue
        stack.extend(gc.get_referents(obj))
    return found, seen


def _setup(household: str, items, seed: int):
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import households
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.planning.planner import plan
    from breakfast_cli.sessions.episode import close_executor, default_detector, executor_in
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    scene = load_scene(households()[household], catalog=catalog)
    with open_world(scene, catalog, seed=seed) as world:
        ex, body, log, _ = executor_in(world, default_detector(catalog), seed=seed, robot="realistic", recovery=True)
        try:
            report = ex.execute(plan(items, catalog, scene))
            yield ex, body, report
        finally:
            close_executor(ex)


@pytest.mark.slow
@pytest.mark.parametrize("household, items", [("tidy", ["milk", "cup"]), ("cluttered", ["milk"])])
def test_nothing_reachable_from_the_mind_is_a_world_object(household, items):
    for ex, body, report in _setup(household, items, seed=1):
        found, walked = reachable_world_objects(ex)
        assert not found, found[:5]
        # the walk saw the mind whole: its port, its localiser's filter, its self-model
        assert {id(ex.hw), id(ex.localiser), id(ex.robot.model), id(ex.nav)} <= walked and len(walked) > 500
        assert any(c["kind"] == "look" for c in report.checks)  # it really worked
        # and the walk is not blind: a world object planted behind a private attribute or in
        # a closure is found
        ex.localiser._peek = body
        assert reachable_world_objects(ex)[0]
        del ex.localiser._peek
        ex.robot._truth = lambda: body.true_base_pose()
        assert reachable_world_objects(ex)[0]
        del ex.robot._truth


@pytest.mark.slow
def test_calibration_mind_reaches_no_world_object():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.robot.calibration import calibrate
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    with open_world(load_scene(catalog=catalog), catalog, seed=2) as world:
        world.keep_awake()
        with robot_in(world, "realistic", seed=2, robot_seed=1) as (_, _, _, mind):
            calibrate(mind, poses=3, rng=np.random.default_rng(0))
            found, walked = reachable_world_objects(mind)
    assert not found and id(mind.hw) in walked, found[:5]


@pytest.mark.slow
def test_the_env_mind_reaches_no_world_object_and_info_holds_no_truth():
    require_extra("gymnasium", "env")
    from breakfast_cli.env import BreakfastEnv, PlannerAgent

    env = BreakfastEnv(robot="realistic", max_steps=30)
    try:
        obs, info = env.reset(seed=3, options={"breakfast": ["cup"]})
        agent = PlannerAgent(env)
        truth_keys = {"pe", "me", "ge", "delivered", "pose_error_m", "perceived_error_m"}
        while True:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
            if terminated or truncated:
                break
            assert "evaluation" not in info and "outcome" not in info
            for o in info["objects"]:
                assert not truth_keys & set(o), o  # only what the robot knows of each object
        found, _ = reachable_world_objects(env.unwrapped.ex)
        assert not found, found[:5]
        ev = info["evaluation"]  # the scorer's truth, at the end only
        assert {o["item"] for o in ev["objects"]} == {"cup"} and truth_keys <= set(ev["objects"][0])
        assert ev["correct"] == info["outcome"]["correct"]
    finally:
        env.close()


def test_the_port_is_a_fetch_and_nothing_more():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.port.fetch import FetchPort, NoSuchSensor
    from breakfast_cli.sessions.episode import build_hardware
    from breakfast_cli.world.driver import serve_hardware
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    with open_world(load_scene(catalog=catalog), catalog, seed=0, settle=0.0) as world:
        body, hw, _, _ = build_hardware(world, "realistic", 0, 0)
        port = serve_hardware(hw)
        try:
            for names in (["base_x"], ["base_y", "head_pan"], ["base_theta"]):
                with pytest.raises(NoSuchSensor):
                    port.encoders(names)
                with pytest.raises(NoSuchSensor):
                    hw.encoders(names)
            with pytest.raises(NoSuchSensor, match="ideal robot"):
                port.mocap_pose()
            # the audit's mutation: the true pose behind a private attribute is not there
            for leak in ("_odometry", "_body", "_log", "_user", "_hw", "__dict__"):
                assert not hasattr(port, leak)
            assert set(FetchPort.__slots__) == {"_ch", "_queue", "_time", "_dt", "_odom", "_mocap", "_enc"}
            assert not hasattr(port, "finger_contacts")  # a Fetch gripper has no tactile pads
            state = port.gripper_state()
            assert set(state) == {"position", "effort", "stalled", "reached_goal"}
            assert isinstance(state["stalled"], bool) and state["position"] > 0.05
            frame = port.camera_frame("qvga")
            assert frame.pose is None and frame.label_mask is None
            assert len(port.encoders(["head_pan", "l_finger"])) == 2
            assert not reachable_world_objects(port)[0]
        finally:
            port.close()


@pytest.mark.slow
def test_the_gripper_feels_a_grasp_by_its_stall_and_an_empty_close_by_its_goal():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import build_hardware
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    with open_world(load_scene(catalog=catalog), catalog, seed=0, settle=0.0) as world:
        _, hw, _, _ = build_hardware(world, "ideal", 0, 0)
        hw.gripper_command(0.0, 40.0)
        hw.step(240)
        empty = hw.gripper_state()
    assert empty["reached_goal"] and not empty["stalled"] and empty["position"] < 0.01
    for ex, _, report in _setup("tidy", ["milk"], seed=0):
        assert report.objects[0].tries, "the robot tried to pick"
        closed = [line for line in report.log if line.startswith("[") and "pick milk: ok" in line]
        assert closed, report.log  # the grasp was verified by position, effort and stall alone


def test_the_realistic_robot_is_told_its_start_with_error_and_converges():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import robot_in, told_start
    from breakfast_cli.world.user import BY_HAND_SIGMA
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    start = scene.robot_start
    assert told_start(start, "ideal", 5) == tuple(start)
    errors = [math.hypot(*(np.subtract(told_start(start, "realistic", s)[:2], start[:2]))) for s in range(40)]
    assert 0.3 * BY_HAND_SIGMA[0] < float(np.median(errors)) < 3 * BY_HAND_SIGMA[0]
    seed = int(np.argmax(errors))  # the worst-told start of those seeds
    with open_world(scene, catalog, seed=seed, settle=0.0) as world, \
            robot_in(world, "realistic", seed=seed) as (body, _, _, robot):
        told = robot.base_pose()
        robot.step(2.0)  # standing still: the laser pulls the belief in
        believed, true = robot.base_pose(), body.true_base_pose()
    assert math.dist(told[:2], true[:2]) > 0.05
    assert math.dist(believed[:2], true[:2]) < 0.02


@pytest.mark.slow
def test_the_start_counts_in_the_localisation_error():
    for ex, _, report in _setup("tidy", ["cup"], seed=4):
        assert report.checks[0]["tag"] == "start" and report.checks[0]["kind"] == "start"


@pytest.mark.slow
def test_teaching_looks_through_the_believed_camera(monkeypatch):
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.perception.detector import load_detector
    from breakfast_cli.sessions.teaching import see_sim_placement

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    det = load_detector(None, catalog)
    poses = []
    real = det.detect
    monkeypatch.setattr(det, "detect", lambda rgb, depth, intr, pose: (poses.append(pose), real(rgb, depth, intr, pose))[1])
    seen = see_sim_placement(scene, catalog, ["milk", "cup"], seed=0, detector=det, robot="realistic", robot_seed=3)
    assert poses and all(p is not None for p in poses)
    assert set(seen.seen) <= set(catalog.names)
    ideal = []
    monkeypatch.setattr(det, "detect", lambda rgb, depth, intr, pose: (ideal.append(pose), real(rgb, depth, intr, pose))[1])
    see_sim_placement(scene, catalog, ["milk", "cup"], seed=0, detector=det, robot="ideal")
    # the realistic robot's believed camera is not the ideal one's (its mount error, its head)
    assert max(math.dist(a.t, b.t) for a, b in zip(poses, ideal)) > 1e-3
