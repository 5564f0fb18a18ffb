"""The base's moves of a setup, for studying localisation along real routes (tests, bench).

    route = setup_route(scene, ["milk", "cereal"])   # [("go", pose) | ("dock", xy) | ("wait", s)]
    results = drive_route(robot, Navigator(scene), route, on_stop=callback)

The moves are the executor's: to the kitchen table, stage and dock at the object, wait as if
grasping, undock, then stage and dock at the object's dining slot, wait, undock.
"""

from __future__ import annotations

from breakfast_cli.house.scene import Scene
from breakfast_cli.robot.navigation import Navigator

WORK_PAUSE = 2.0  # simulated s docked at a table (where the robot would look and grasp)


def setup_route(scene: Scene, items) -> list[tuple]:
    nav = Navigator(scene)
    dining = scene.dining
    route: list[tuple] = []
    for k, item in enumerate(items):
        table = scene.table_of(item)
        obj_xy = table.to_world(scene.objects[item].at)
        slot_xy = dining.to_world(dining.slots[k % len(dining.slots)])
        route.append(("go", table.approach))
        for t, xy in ((table, obj_xy), (dining, slot_xy)):
            work, stage = nav.work_pose(t, xy)
            route += [("go", stage), ("dock", work[:2]), ("wait", WORK_PAUSE), ("dock", stage[:2])]
    return route


def drive_route(robot, nav, route, on_stop=None) -> list:
    """Drive along a route; the NavResults.  `on_stop(kind)` after every move, the base at rest."""
    out = []
    for kind, arg in route:
        if kind == "go":
            out.append(nav.go_to(robot, arg))
        elif kind == "dock":
            out.append(nav.dock(robot, arg))
        else:
            robot.step(arg)
        if on_stop is not None:
            on_stop(kind)
    return out
