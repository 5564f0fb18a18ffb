"""The mapping run's driving (world side): a person teleoperates the robot round the empty house.

    bag = drive_mapping_run(scene, catalog, seed=0, robot_seed=0)
    bag.odometry   # [(x, y, yaw)] in the odometry frame, one per scan (what /odom said then)
    bag.scans      # [np.ndarray] full laser scans (what /base_scan said), the laser's noise and
                   # this robot's systematic range error in them
    bag.truth      # [(x, y, yaw)] the base's true pose at each scan: for the error report only
    bag.sim_seconds, bag.distance_m

As a Fetch owner drives the robot with the joystick while gmapping or Karto records (Fetch's
fetch_navigation/launch/build_map.launch), the person here sees the house and the robot: the
route is planned on the true floor plan and steered by the true pose, because it is the
person's eyes, not the robot's.  The robot records only what its own sensors say at the
laser's rate (15 Hz), like `rosbag record /odom /base_scan`; the mapping (robot/slam.py) is
handed that record and nothing else.  The truth column travels beside it for the error report.

The route: from the dock to a point in front of every table and round the room's corners
(each set back from the walls and tables by the base's radius and a margin), then back to the
dock, so the run ends where it began (a loop to close).  Each leg is the shortest way on a 5 cm
grid of the floor plan, cut to straight stretches where the way is clear; the person turns on
the spot, then drives straight, at a walking pace.
"""

from __future__ import annotations

import dataclasses
import heapq
import math
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.body.spec import BASE_RADIUS
from breakfast_cli.house.floor_map import floor_grid

GRID = 0.05  # m, the route planner's cells
CLEARANCE = BASE_RADIUS + 0.2  # m from the base centre to anything, driving by hand
CORNER_SETBACK = 1.0  # m from each wall at the room's corners
TABLE_STANDOFF = 0.6  # m beyond a table's approach pose, away from the table
# A person's joystick pace (Fetch's teleop tops out at 1.0 m/s; a careful driver goes slower).
DRIVE_SPEED, TURN_SPEED = 0.4, 0.6  # m/s, rad/s
CONTROL_HZ = 60.0
MAX_SECONDS = 1200.0  # simulated; a route that cannot be driven in this ends the run


@dataclass
class MappingBag:
    odometry: list = field(default_factory=list)
    scans: list = field(default_factory=list)
    truth: list = field(default_factory=list)
    sim_seconds: float = 0.0
    distance_m: float = 0.0
    laser_range_bias_m: float = 0.0  # world side: this robot's systematic range error


def empty_house(scene):
    """The household as its owner maps it: tables and walls, nothing on the floor or tables."""
    return dataclasses.replace(scene, objects={}, distractors={})


def _free_grid(scene):
    occ, origin = floor_grid(scene, GRID, height=math.inf)  # a table as its whole top: the base cannot pass under
    import cv2

    r = int(math.ceil(CLEARANCE / GRID))
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))
    blocked = cv2.dilate(occ.astype(np.uint8), kernel) > 0
    return ~blocked, origin


def _cell(origin, xy):
    return (int(math.floor((xy[0] - origin[0]) / GRID)), int(math.floor((xy[1] - origin[1]) / GRID)))


def _centre(origin, c):
    return (origin[0] + (c[0] + 0.5) * GRID, origin[1] + (c[1] + 0.5) * GRID)


def _nearest_free(free, c):
    if 0 <= c[0] < free.shape[0] and 0 <= c[1] < free.shape[1] and free[c]:
        return c
    cells = np.argwhere(free)
    if not len(cells):
        raise ValueError("the house has no floor the base can drive on")
    k = int(np.argmin(((cells - np.array(c)) ** 2).sum(axis=1)))
    return tuple(int(v) for v in cells[k])


def _shortest(free, a, b):
    """Dijkstra on 8-connected cells (a few thousand cells: a person's route, planned once)."""
    dist, prev = {a: 0.0}, {}
    todo = [(0.0, a)]
    steps = [(1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
             (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2)), (-1, 1, math.sqrt(2)), (-1, -1, math.sqrt(2))]
    while todo:
        d, c = heapq.heappop(todo)
        if c == b:
            break
        if d > dist[c]:
            continue
        for di, dj, w in steps:
            n = (c[0] + di, c[1] + dj)
            if 0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1] and free[n] and d + w < dist.get(n, math.inf):
                dist[n], prev[n] = d + w, c
                heapq.heappush(todo, (d + w, n))
    if b not in dist:
        raise ValueError("no way between two of the route's points")
    path = [b]
    while path[-1] != a:
        path.append(prev[path[-1]])
    return path[::-1]


def _clear(free, a, b):
    n = int(max(abs(b[0] - a[0]), abs(b[1] - a[1]))) * 2 + 1
    for t in np.linspace(0.0, 1.0, n):
        c = (int(round(a[0] + t * (b[0] - a[0]))), int(round(a[1] + t * (b[1] - a[1]))))
        if not free[c]:
            return False
    return True


def _straighten(free, path):
    out, k = [path[0]], 0
    while k < len(path) - 1:
        j = len(path) - 1
        while j > k + 1 and not _clear(free, path[k], path[j]):
            j -= 1
        out.append(path[j])
        k = j
    return out


def covering_route(scene) -> list[tuple[float, float]]:
    """The person's route (world xy): dock, in front of each table, the room's corners, dock."""
    import cv2

    free, origin = _free_grid(scene)
    start = scene.robot_start
    # only the floor the dock connects to (a corner behind a table is skipped for its nearest)
    _, labels = cv2.connectedComponents(free.astype(np.uint8), connectivity=8)
    dock = _nearest_free(free, _cell(origin, (start[0], start[1])))
    free = labels == labels[dock]
    stops = []
    for t in scene.tables.values():
        ax, ay, ayaw = t.approach  # facing the table: stand further back along the way it faces
        stops.append((ax - TABLE_STANDOFF * math.cos(ayaw), ay - TABLE_STANDOFF * math.sin(ayaw)))
    rx, ry = scene.room
    hx, hy = rx / 2 - CORNER_SETBACK, ry / 2 - CORNER_SETBACK
    stops += [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
    # visit them in the order of their bearing round the room's centre, from the dock's
    ref = math.atan2(start[1], start[0]) if math.hypot(start[0], start[1]) > 0.5 else 0.0
    stops.sort(key=lambda p: (math.atan2(p[1], p[0]) - ref) % (2 * math.pi))
    cells = [_nearest_free(free, _cell(origin, (start[0], start[1])))]
    cells += [_nearest_free(free, _cell(origin, p)) for p in stops]
    cells.append(cells[0])
    route = [(float(start[0]), float(start[1]))]
    for a, b in zip(cells, cells[1:]):
        if a == b:
            continue
        for c in _straighten(free, _shortest(free, a, b))[1:]:
            route.append(_centre(origin, c))
    route[-1] = (float(start[0]), float(start[1]))
    return route


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def drive_mapping_run(scene, catalog, seed: int = 0, robot_seed: int = 0, route=None, progress=None) -> MappingBag:
    """Teleoperate the realistic robot `robot_seed` along the covering route in the empty house
    and record its odometry and laser scans (see the module's note)."""
    from breakfast_cli.world.body import RobotBody
    from breakfast_cli.world.flaws import RobotFlaws
    from breakfast_cli.world.laser import FETCH_LASER, scan
    from breakfast_cli.world.odometry import FETCH_SLIP, WheelOdometry
    from breakfast_cli.world.world import open_world

    house = empty_house(scene)
    route = covering_route(house) if route is None else list(route)
    flaws = RobotFlaws.from_seed(robot_seed)
    with open_world(house, catalog, seed=seed) as world:
        body = RobotBody(world.client, start=house.robot_start, flaws=flaws)
        odo = WheelOdometry(body.true_base_pose(), FETCH_SLIP, np.random.default_rng([robot_seed, 0x0D0]),
                            slip_rng=np.random.default_rng([seed, 0x0D0, 0x3A9]))
        laser_rng = np.random.default_rng([seed, 0x1A5E, 0x3A9])
        bag = MappingBag(laser_range_bias_m=flaws.laser_range_bias)
        tick = max(1, int(round(1.0 / CONTROL_HZ / body.dt)))
        per_scan = max(1, int(round(CONTROL_HZ / FETCH_LASER.rate_hz)))
        ticks = 0

        def record():
            truth = body.true_base_pose()
            bag.odometry.append(odo.pose)
            bag.scans.append(scan(world.client, truth, FETCH_LASER, laser_rng, ignore_body=body.body,
                                  range_bias=flaws.laser_range_bias))
            bag.truth.append(truth)

        def control(v, w):
            nonlocal ticks
            body.command_base(v, w)
            body.step(tick)
            odo.update(body.true_base_pose())
            ticks += 1
            if ticks % per_scan == 0:
                record()
            if ticks / CONTROL_HZ > MAX_SECONDS:
                raise ValueError("the mapping route took longer than a person would drive")

        record()
        for k, goal in enumerate(route[1:], 1):
            while True:  # turn on the spot towards the next point
                x, y, th = body.true_base_pose()
                if math.hypot(goal[0] - x, goal[1] - y) < 0.02:
                    break
                err = _wrap(math.atan2(goal[1] - y, goal[0] - x) - th)
                if abs(err) < 0.02:
                    break
                control(0.0, max(-TURN_SPEED, min(TURN_SPEED, 2.0 * err)))
            while True:  # then straight, steering a little, slowing at the end
                x, y, th = body.true_base_pose()
                dx, dy = goal[0] - x, goal[1] - y
                ahead = math.cos(th) * dx + math.sin(th) * dy
                if ahead < 0.02:
                    break
                err = _wrap(math.atan2(dy, dx) - th)
                control(min(DRIVE_SPEED, 0.3 + 0.5 * ahead), max(-TURN_SPEED, min(TURN_SPEED, 1.5 * err)))
            if progress is not None:
                progress(k, len(route) - 1)
        while True:  # back on the dock as it started: facing the way it faced (the loop to close)
            err = _wrap(house.robot_start[2] - body.true_base_pose()[2])
            if abs(err) < 0.02:
                break
            control(0.0, max(-TURN_SPEED, min(TURN_SPEED, 2.0 * err)))
        for _ in range(int(CONTROL_HZ / 2)):  # stop, and let the last scans come in standing
            control(0.0, 0.0)
        bag.sim_seconds = round(ticks / CONTROL_HZ, 3)
        bag.distance_m = round(odo.distance, 3)
    return bag
