"""Navigation, and the executor end to end: perceive, pick, carry, place, score.

The detector here is a stand-in written for these tests: it sees only the rendered depth and
RGB images and the camera pose (points above the table height the robot's map gives,
connected pixels, nearest catalog colour (a printed object's mean texture colour) among the
objects the map says are on that table, centre from the top face).  No ground truth enters it.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.scene import load_scene
from breakfast_cli.planning.planner import Step, plan
from breakfast_cli.robot.navigation import BASE_RADIUS, Navigator, OccupancyGrid

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped


@pytest.fixture(scope="module")
def catalog():
    return load_catalog()


@pytest.fixture(scope="module")
def scene(catalog):
    return load_scene(catalog=catalog)


def seen_colour(obj):
    """The colour a camera sees of an object on average: its flat colour, or its label's texture."""
    if obj.label is None:
        return obj.colour
    from breakfast_cli.world.textures import texture_image

    return tuple(texture_image(obj).reshape(-1, 3).mean(axis=0) / 255.0)


def standin_detector(catalog, scene):
    import cv2

    def detect(rgb, depth, intr, pose):
        h, w = depth.shape
        v, u = np.mgrid[0:h, 0:w]
        z = depth.astype(np.float64)
        pc = np.stack([(u - intr.cx) / intr.fx * z, (v - intr.cy) / intr.fy * z, z], axis=-1).reshape(-1, 3)
        pts = pose.to_world(pc).reshape(h, w, 3)
        out = []
        for table in scene.tables.values():
            top = table.size[2]
            c, s = math.cos(-table.yaw), math.sin(-table.yaw)
            dx, dy = pts[..., 0] - table.center[0], pts[..., 1] - table.center[1]
            lx, ly = c * dx - s * dy, s * dx + c * dy
            mask = ((z > 0) & (pts[..., 2] > top + 0.008) & (pts[..., 2] < top + 0.4)
                    & (np.abs(lx) < table.size[0] / 2) & (np.abs(ly) < table.size[1] / 2))
            if not mask.any():
                continue
            names = [n for n, pl in scene.objects.items() if pl.table == table.name]
            cols = np.array([seen_colour(catalog.get(n)) for n in names])
            count, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
            for k in range(1, count):
                if stats[k, cv2.CC_STAT_AREA] < 150:
                    continue
                sel = lab == k
                p = pts[sel]
                colour = rgb[sel].mean(axis=0) / 255.0
                chroma = lambda c: c / max(np.linalg.norm(c), 1e-6)  # noqa: E731
                d = [np.linalg.norm(chroma(colour) - chroma(cc)) + 0.5 * abs(np.linalg.norm(colour) - np.linalg.norm(cc))
                     for cc in cols]
                label = names[int(np.argmin(d))]
                topf = p[p[:, 2] > np.percentile(p[:, 2], 97) - 0.006]
                xy = np.median(topf[:, :2], axis=0)
                zc = top + catalog.get(label).size[2] / 2
                box = (int(stats[k, 0]), int(stats[k, 1]), int(stats[k, 2]), int(stats[k, 3]))
                out.append(SimpleNamespace(label=label, score=1.0, box=box, position=(xy[0], xy[1], zc)))
        return out

    return detect


# -- navigation --------------------------------------------------------------------------------

def test_grid_paths_keep_clear_of_tables(scene):
    grid = OccupancyGrid.from_scene(scene)
    path = grid.plan(scene.robot_start[:2], scene.tables["kitchen-3"].approach[:2])
    assert path and path[0] == pytest.approx(scene.robot_start[:2]) and len(path) >= 2
    for a, b in zip(path, path[1:]):
        for k in range(21):
            x, y = a[0] + (b[0] - a[0]) * k / 20, a[1] + (b[1] - a[1]) * k / 20
            assert OccupancyGrid.clearance_at(scene, x, y) > BASE_RADIUS
    # from the dining table to a kitchen table: the way is around nothing, but never through
    assert grid.plan(scene.dining.approach[:2], scene.tables["kitchen-1"].approach[:2])


def test_unreachable_goal_is_a_failure_not_a_teleport(scene):
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    with open_world(scene, load_catalog(), seed=0) as world, robot_in(world, "ideal") as (_, _, _, robot):
        nav = Navigator(scene)
        res = nav.go_to(robot, (3.0, 0.0, 0.0))  # the middle of kitchen-2
        assert not res.ok and "no collision-free base path" in res.reason
        assert robot.base_pose() == pytest.approx(scene.robot_start, abs=1e-3)
        res = nav.go_to(robot, (9.0, 0.0, 0.0))  # outside the house
        assert not res.ok


@pytest.mark.parametrize("kind", ["ideal", "realistic"])
def test_robot_drives_between_tables(scene, catalog, kind):
    """The base goes where its estimate says it should: exactly (ideal) or within what
    odometry and the laser allow (realistic), and the truth is not far from the belief."""
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    tol = 0.01 if kind == "ideal" else 0.05
    with open_world(scene, catalog, seed=0) as world, robot_in(world, kind) as (body, _, _, robot):
        nav = Navigator(scene)
        for name in ("kitchen-1", "dining", "kitchen-3"):
            goal = scene.tables[name].approach
            t0 = robot.sim_time
            res = nav.go_to(robot, goal)
            assert res.ok, res.reason
            x, y, yaw = robot.base_pose()
            # where it believes it is: on the goal when it stopped, then a scan at rest may move the belief
            assert math.hypot(x - goal[0], y - goal[1]) < (0.01 if kind == "ideal" else 0.03)
            assert abs((yaw - goal[2] + math.pi) % (2 * math.pi) - math.pi) < (0.01 if kind == "ideal" else 0.02)
            tx, ty, tyaw = body.true_base_pose()  # where it is (the test's view, not the robot's)
            assert math.hypot(tx - goal[0], ty - goal[1]) < tol
            assert robot.sim_time - t0 >= res.distance / 1.0  # no faster than the top speed
        # nothing on the tables was disturbed by the drive
        assert all(world.on_table(n) == pl.table for n, pl in scene.objects.items())


# -- executor ---------------------------------------------------------------------------------

def _run(items, scene, catalog, seed=0, detect=None, robot="ideal", steps=None):
    from breakfast_cli.sessions.episode import execute_in
    from breakfast_cli.world.world import open_world

    steps = steps or plan(catalog.canonical(items), catalog, scene)
    with open_world(scene, catalog, seed=seed) as world:
        result = execute_in(world, steps, detect or standin_detector(catalog, scene), seed=seed, robot=robot)
        final = {n: world.object_pose(n) for n in items}
        tables = {n: world.on_table(n) for n in items}
    return result, final, tables


@pytest.mark.slow
def test_pick_and_place_one_object_end_to_end(scene, catalog):
    result, final, tables = _run(["milk"], scene, catalog, seed=0)
    (o,) = result.objects
    assert o.item == "milk" and o.delivered and not (o.me or o.ge or o.user_fetch), result.log
    assert result.correct
    assert tables["milk"] == "dining"
    slot = scene.dining.to_world(scene.dining.slots[0])
    assert math.hypot(final["milk"][0][0] - slot[0], final["milk"][0][1] - slot[1]) == pytest.approx(o.pose_error_m)
    assert o.pose_error_m < 0.05
    assert result.sim_seconds > 10  # it drove and worked: minutes of the paper, seconds here
    assert any("pick milk: ok" in line for line in result.log)


@pytest.mark.slow
def test_json_contract_and_user_fetch(scene, catalog):
    result, _, tables = _run(["honey", "banana"], scene, catalog, seed=1)
    doc = result.to_json()
    assert set(doc) == {"correct", "objects", "sim_seconds", "wall_seconds", "timing", "robot", "contacts"}
    assert set(doc["contacts"]) == {"distractors", "other_objects", "knocked_over", "moved", "obstacles_touched"}
    assert doc["timing"]["cpu_seconds"] > 0 and doc["timing"]["wall_seconds"] == doc["wall_seconds"]
    assert set(doc["robot"]) >= {"kind", "household", "localisation_error_m", "camera_error_m"}
    assert doc["robot"]["kind"] == "ideal" and doc["robot"]["household"] == "tidy"
    assert doc["robot"]["localisation_error_m"] == {"mean": 0.0, "max": 0.0} and doc["robot"]["camera_error_m"] == 0.0
    assert doc["robot"]["calibrated"] is False and doc["robot"]["camera_mount_error_m"] == 0.0
    by = {o["item"]: o for o in doc["objects"]}
    assert set(by) == {"honey", "banana"}
    for o in doc["objects"]:
        assert set(o) >= {"item", "delivered", "pe", "me", "ge", "user_fetch", "pose_error_m", "note",
                          "attempts", "perceived_error_m"}
    assert by["honey"]["attempts"] >= 1 and by["banana"]["attempts"] == 0
    assert by["banana"]["user_fetch"] and by["banana"]["pose_error_m"] is None
    assert tables["banana"] == "dining"  # the user carried it over
    assert not by["honey"]["user_fetch"]
    assert doc["correct"] == by["honey"]["delivered"]


@pytest.mark.slow
def test_an_object_never_seen_fails_alone_and_the_run_goes_on(scene, catalog):
    base = standin_detector(catalog, scene)

    def blind_to_cup(rgb, depth, intr, pose):
        return [d for d in base(rgb, depth, intr, pose) if d.label != "cup"]

    result, _, tables = _run(["milk", "cup"], scene, catalog, seed=2, detect=blind_to_cup)
    by = {o.item: o for o in result.objects}
    assert by["cup"].me and by["cup"].pe and not by["cup"].delivered
    assert "not detected" in by["cup"].reason
    assert by["milk"].delivered  # the other object is still served
    assert not result.correct
    looks = [line for line in result.log if "no cup in view" in line]
    assert 1 < len(looks) <= 6  # the head moved and tried again, a bounded number of times
    assert tables["cup"] == "kitchen-1"


def test_steps_of_an_unknown_action_fail_cleanly(scene, catalog):
    result, _, _ = _run(["milk"], scene, catalog, detect=lambda *a: [],
                        steps=[Step("dance", object="milk", table="kitchen-1")])
    assert not result.correct and result.objects[0].me


@pytest.mark.slow
def test_an_unreachable_table_is_a_reported_failure(scene, catalog):
    """A user's scene whose kitchen-3 can only be approached from inside a wall."""
    import dataclasses

    t = scene.tables["kitchen-3"]
    blocked = dataclasses.replace(t, approach=(3.0, 2.95, 0.0))  # against the north wall
    bad = dataclasses.replace(scene, tables={**scene.tables, "kitchen-3": blocked})
    result, _, tables = _run(["milk", "jam"], bad, catalog, seed=3)
    by = {o.item: o for o in result.objects}
    assert by["milk"].delivered
    assert not by["jam"].delivered and by["jam"].me and "no collision-free base path" in by["jam"].reason
    assert tables["jam"] == "kitchen-3"  # nothing teleported it


@pytest.mark.slow
def test_the_shipped_detector_is_the_default(scene, catalog):
    """End to end with perception's trained detector (run_setup's default)."""
    from breakfast_cli.sessions.episode import run_setup

    result = run_setup(["cup", "spoon"], seed=5, catalog=catalog, scene=scene)
    by = {o.item: o for o in result.objects}
    assert by["spoon"].user_fetch
    assert by["cup"].delivered and not by["cup"].pe, result.log
    assert any(line.startswith("[") and "look: cup seen" in line for line in result.log)
    assert result.correct and result.wall_seconds > 0 and result.sim_seconds > 10
