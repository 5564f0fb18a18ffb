"""Things on the floor the map lacks (a bag, a chair): a scene may hold them, bad ones are one-line
errors before any simulation, the robot's laser costmap drives round them without touching them,
and every setup's contacts count what it touched of them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
BAG = "{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [1.0, 0.05, 0.3], mass: 3.0}"
CHAIR = "{name: chair, shape: box, size: [0.45, 0.45, 0.9], at: [1.3, -1.0, 0.2], mass: 6.0}"


def _scene(tmp_path, *entries, name="floor.yaml") -> Path:
    src = (ROOT / "sim_scenes" / "household.yaml").read_text()
    block = "floor_obstacles:\n" + "".join(f"  - {e}\n" for e in entries)
    path = tmp_path / name
    path.write_text(src.replace("objects:\n", block + "objects:\n", 1))
    return path


def test_a_scene_holds_floor_obstacles(tmp_path):
    scene = load_scene(_scene(tmp_path, BAG, "{name: stool, shape: cylinder, size: [0.35, 0.35, 0.45], "
                                              "at: [-1.0, 1.5, 0.0], mass: 2.5}"))
    assert set(scene.floor_obstacles) == {"bag", "stool"}
    assert scene.floor_obstacles["stool"].shape == "cylinder" and scene.floor_obstacles["bag"].mass == 3.0
    assert load_scene(ROOT / "sim_scenes" / "household.yaml").floor_obstacles == {}


@pytest.mark.parametrize("entry, fault", [
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [3.0, 0.0, 0.0], mass: 3.0}", "overlaps table 'kitchen-2'"),
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [3.9, 2.9, 0.0], mass: 3.0}", "runs into a wall"),
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [0.1, 0.1, 0.0], mass: 3.0}", "stands on the dock"),
    # three sofas across the room, wall to wall bar a hand's breadth: no way to the dining table
    ("\n  - ".join(f"{{name: sofa_{k}, shape: box, size: [0.8, 1.9, 0.8], at: [-1.0, {y}, 0.0], mass: 40.0}}"
                    for k, y in enumerate((-1.95, 0.0, 1.95))), "no way from the dock to table 'dining'"),
    ("{name: bag, shape: sphere, size: [0.4, 0.3, 0.35], at: [1.0, 0.0, 0.0], mass: 3.0}", "shape must be one of"),
    ("{name: bag, shape: cylinder, size: [0.4, 0.3, 0.35], at: [1.0, 0.0, 0.0], mass: 3.0}", "diameter, diameter"),
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [1.0, 0.0], mass: 3.0}", "at must be"),
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [1.0, 0.0, 0.0], mass: 0}", "mass must be"),
    ("{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [1.0, 0.0, 0.0]}", "missing mass"),
    ("{name: milk, shape: box, size: [0.4, 0.3, 0.35], at: [1.0, 0.0, 0.0], mass: 3.0}", "name is taken"),
])
def test_bad_floor_obstacles_are_one_line_errors(tmp_path, entry, fault):
    with pytest.raises(BreakfastError, match=fault) as e:
        load_scene(_scene(tmp_path, entry))
    assert "\n" not in str(e.value)


def test_a_bad_floor_obstacle_exits_2_before_any_simulation(run, tmp_path):
    path = _scene(tmp_path, "{name: bag, shape: box, size: [0.4, 0.3, 0.35], at: [3.0, 0.0, 0.0], mass: 3.0}")
    run("teach", "--from-file", "paper-7")
    err = run("--scene", path, "serve", "milk-in-a-cup", "--sim", code=2).stderr
    assert "overlaps table 'kitchen-2'" in err


def test_the_costmap_keeps_what_the_map_does_not_explain():
    """Returns off a wall or a marked table's leg are the house; a return in open floor is kept,
    and the corridor ahead reports how far short of it the base's front is."""
    from breakfast_cli.body.sensors import FETCH_LASER
    from breakfast_cli.house.floor_map import cast_rays, floor_grid
    from breakfast_cli.robot.costmap import ObstacleLayer, ahead_free

    scene = load_scene(ROOT / "sim_scenes" / "household.yaml")
    occ, origin = floor_grid(scene, 0.01, height=FETCH_LASER.mount_z)
    pose = (0.0, 0.0, 0.0)
    angles = np.linspace(-math.radians(110), math.radians(110), FETCH_LASER.beams)
    mount = (FETCH_LASER.mount_x, 0.0)
    empty = cast_rays(occ, origin, 0.01, mount, angles, FETCH_LASER.max_range)
    from breakfast_cli.robot.navigation import OccupancyGrid

    layer = ObstacleLayer(scene, FETCH_LASER, OccupancyGrid.clearance_at)
    assert layer.add_scan(pose, empty) == 0 and layer.ahead(pose, 0.0, 3.0) is None
    # a 30 cm box at 1.2 m ahead: its face at x = 1.05
    bag = occ.copy()
    i0, j0 = int((1.05 - origin[0]) / 0.01), int((-0.15 - origin[1]) / 0.01)
    bag[i0:i0 + 30, j0:j0 + 30] = True
    seen = cast_rays(bag, origin, 0.01, mount, angles, FETCH_LASER.max_range)
    assert layer.add_scan(pose, seen) >= 3
    gap = layer.ahead(pose, 0.0, 3.0)
    assert gap == pytest.approx(1.05 - 0.26, abs=0.06)  # from the base's front (radius 0.26 m)
    assert layer.ahead(pose, math.pi / 2, 3.0) is None  # not in the way going sideways
    assert ahead_free(layer.grid(_static(scene)), (0.0, 0.0), (2.0, 0.0)) is False


def _static(scene):
    from breakfast_cli.robot.navigation import OccupancyGrid

    return OccupancyGrid.from_scene(scene)


@pytest.mark.slow
def test_a_bag_and_a_chair_are_driven_round_without_a_touch(tmp_path):
    """From the dock to kitchen-2, straight through where the bag stands: over three seeds the
    robot gets there the long way, having touched neither."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.robot.navigation import Navigator
    from breakfast_cli.sessions.episode import robot_in, surveyed_site
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    scene = load_scene(_scene(tmp_path, BAG, CHAIR), catalog=catalog)
    goal = scene.tables["kitchen-2"].approach
    for seed in range(3):
        with open_world(scene, catalog, seed=seed, settle=0.0) as w, \
                robot_in(w, "realistic", seed) as (body, _, log, robot):
            robot.set_time_step(1 / 120)
            robot.step(0.5)
            result = Navigator(surveyed_site(w.scene).mind_scene()).go_to(robot, goal)
            assert result.ok, result.reason
            assert result.distance > math.dist(scene.robot_start[:2], goal[:2]) + 0.1  # round, not through
            assert math.dist(body.true_base_pose()[:2], goal[:2]) < 0.1
            assert log.contacts.summary([])["obstacles_touched"] == 0


def test_the_house_knows_the_bases_size_as_the_body_does():
    from breakfast_cli.body.spec import BASE_RADIUS
    from breakfast_cli.house import floor_obstacles
    from breakfast_cli.robot.navigation import MARGIN

    assert floor_obstacles.BASE_RADIUS == BASE_RADIUS and floor_obstacles.PLAN_MARGIN == MARGIN
