"""Things on the floor that the robot's map lacks: a bag left out, a chair pulled back.

A scene may list `floor_obstacles:`, each `{name, shape: box | cylinder, size: [x, y, z], at:
[x, y, yaw], mass}` (a cylinder's size is [diameter, diameter, height]).  They were put there
after the map was made, so no site's map shows them; the robot's laser does.

    obstacles = parse_floor_obstacles(raw, where, taken_names)   # {name: FloorObstacle}
    check_floor_obstacles(scene)      # one-line BreakfastError: overlapping a table, a wall or
                                      # the dock, or leaving the dock no way to some table
    obstacle_rects(scene)             # (cx, cy, hx, hy, yaw) of each, for the floor map

No physics here: the world builder makes the bodies (world/world.py).
"""

from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.footprint import footprint, separation

SHAPES = ("box", "cylinder")
FIELDS = {"name", "shape", "size", "at", "mass"}
MAX_OBSTACLES = 32
# The Fetch base's radius (body/spec.BASE_RADIUS; house/ sits below body/, and a test checks
# the two agree) and the navigation's planning margin (robot/navigation.MARGIN): a table a base
# of that size cannot reach is a bad scene, said before any simulation.
BASE_RADIUS, PLAN_MARGIN = 0.26, 0.08
DOCK_KEEP_OUT = BASE_RADIUS + 0.05  # m from the dock's centre: the robot starts there
WAY_GRID = 0.05
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class FloorObstacle:
    name: str
    shape: str
    size: tuple[float, float, float]
    at: tuple[float, float, float]  # x, y, yaw on the floor (world frame)
    mass: float

    def corners(self):
        return footprint("cylinder" if self.shape == "cylinder" else "box", self.size, self.at[0], self.at[1],
                         self.at[2])


def parse_floor_obstacles(raw, where: str, taken=()) -> dict[str, FloorObstacle]:
    if raw is None:
        return {}
    if not isinstance(raw, list) or len(raw) > MAX_OBSTACLES:
        raise BreakfastError(f"{where}: 'floor_obstacles' must be a list of at most {MAX_OBSTACLES} "
                             "{name, shape, size, at, mass}")
    out: dict[str, FloorObstacle] = {}
    for i, item in enumerate(raw):
        w = f"{where}: floor obstacle {i + 1}"
        if not isinstance(item, dict) or not isinstance(item.get("name"), str) or not _NAME.match(item["name"]):
            raise BreakfastError(f"{w}: each needs a name of lower-case letters, digits and _")
        name = item["name"]
        w = f"{where}: floor obstacle '{name}'"
        extra = sorted(str(k) for k in item if k not in FIELDS)
        missing = sorted(FIELDS - set(item))
        if extra or missing:
            raise BreakfastError(f"{w}: {'unknown field ' + extra[0] if extra else 'missing ' + ', '.join(missing)}"
                                 " (fields: name, shape, size, at, mass)")
        if name in out or name in taken:
            raise BreakfastError(f"{w}: the name is taken by another thing in the scene")
        if item["shape"] not in SHAPES:
            raise BreakfastError(f"{w}: shape must be one of {', '.join(SHAPES)}")
        size, at, mass = item["size"], item["at"], item["mass"]
        if not _numbers(size, 3) or not all(0.02 <= v <= 2.0 for v in size):
            raise BreakfastError(f"{w}: size must be [x, y, z] in metres, each from 0.02 to 2")
        if item["shape"] == "cylinder" and size[0] != size[1]:
            raise BreakfastError(f"{w}: a cylinder's size is [diameter, diameter, height]")
        if not _numbers(at, 3) or not all(abs(v) <= 100 for v in at):
            raise BreakfastError(f"{w}: at must be [x, y, yaw] (metres, radians), finite")
        if not _numbers([mass], 1) or not 0.05 <= mass <= 100:
            raise BreakfastError(f"{w}: mass must be in kg, from 0.05 to 100")
        out[name] = FloorObstacle(name, item["shape"], tuple(float(v) for v in size), tuple(float(v) for v in at),
                                  float(mass))
    return out


def _numbers(v, n) -> bool:
    return (isinstance(v, (list, tuple)) and len(v) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v))


def obstacle_rects(scene) -> list:
    """Each floor obstacle as (cx, cy, hx, hy, yaw): a cylinder as the square that holds it."""
    out = []
    for o in getattr(scene, "floor_obstacles", {}).values():
        yaw = 0.0 if o.shape == "cylinder" else o.at[2]
        out.append((o.at[0], o.at[1], o.size[0] / 2, o.size[1] / 2, yaw))
    return out


def check_floor_obstacles(scene) -> None:
    """Each obstacle inside the room, clear of every table and of the dock; and a way, for the
    base, from the dock to every table's approach pose.  A one-line BreakfastError if not."""
    obstacles = getattr(scene, "floor_obstacles", {})
    if not obstacles:
        return
    src = scene.source
    rx, ry = scene.room
    sx, sy = scene.robot_start[0], scene.robot_start[1]
    for o in obstacles.values():
        corners = o.corners()
        if any(abs(x) >= rx / 2 or abs(y) >= ry / 2 for x, y in corners):
            raise BreakfastError(f"{src}: floor obstacle '{o.name}' runs into a wall (the room is {rx:g} x {ry:g} m)")
        for t in scene.tables.values():
            if separation(corners, footprint("box", t.size, t.center[0], t.center[1], t.yaw)) < 0.0:
                raise BreakfastError(f"{src}: floor obstacle '{o.name}' overlaps table '{t.name}'")
        if _point_to_corners(corners, (sx, sy)) < DOCK_KEEP_OUT:
            raise BreakfastError(f"{src}: floor obstacle '{o.name}' stands on the dock, where the robot starts")
    free, origin = _drivable(scene)
    seen = _reach(free, _cell(origin, (sx, sy)))
    for t in scene.tables.values():
        c = _cell(origin, t.approach)
        if not (0 <= c[0] < free.shape[0] and 0 <= c[1] < free.shape[1]) or not seen[c]:
            raise BreakfastError(f"{src}: the floor obstacles leave the robot no way from the dock to table '{t.name}'")


def _point_to_corners(corners, p) -> float:
    """Distance from p to a convex quadrilateral (0 inside)."""
    d = math.inf
    inside = True
    for k in range(4):
        (x0, y0), (x1, y1) = corners[k], corners[(k + 1) % 4]
        ex, ey = x1 - x0, y1 - y0
        t = max(0.0, min(1.0, ((p[0] - x0) * ex + (p[1] - y0) * ey) / (ex * ex + ey * ey)))
        d = min(d, math.hypot(p[0] - x0 - t * ex, p[1] - y0 - t * ey))
        if ex * (p[1] - y0) - ey * (p[0] - x0) < 0:
            inside = False
    return 0.0 if inside else d


def _drivable(scene):
    """Cells where the base's centre may be: clear of walls, table tops and floor obstacles by
    the base's radius and the planning margin, as the robot's navigation plans."""
    from breakfast_cli.house.geometry import room_cells

    gx, gy, clear, origin = room_cells(scene.room, WAY_GRID)
    rects = [(t.center[0], t.center[1], t.size[0] / 2, t.size[1] / 2, t.yaw) for t in scene.tables.values()]
    for cx, cy, hx, hy, yaw in rects + obstacle_rects(scene):
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = c * (gx - cx) + s * (gy - cy), -s * (gx - cx) + c * (gy - cy)
        clear = np.minimum(clear, np.hypot(np.maximum(np.abs(lx) - hx, 0.0), np.maximum(np.abs(ly) - hy, 0.0)))
    return clear > BASE_RADIUS + PLAN_MARGIN, origin


def _cell(origin, xy):
    return (int(math.floor((xy[0] - origin[0]) / WAY_GRID)), int(math.floor((xy[1] - origin[1]) / WAY_GRID)))


def _reach(free: np.ndarray, start) -> np.ndarray:
    seen = np.zeros_like(free)
    if not (0 <= start[0] < free.shape[0] and 0 <= start[1] < free.shape[1]) or not free[start]:
        return seen
    todo = deque([start])
    seen[start] = True
    while todo:
        i, j = todo.popleft()
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (i + di, j + dj)
            if 0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1] and free[n] and not seen[n]:
                seen[n] = True
                todo.append(n)
    return seen
