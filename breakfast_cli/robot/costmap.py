"""What the laser sees that the map lacks: a local obstacle layer for the base's planner.

Robot side, as move_base's local costmap takes Fetch's base laser (fetch_navigation's
costmap_local.yaml: an obstacle layer from /base_scan).  Each scan's returns are placed in the
map frame from the pose the robot believes; a return that the map explains (within EXPLAINED of
a wall or a marked table, the localiser's and the marks' errors together) is the house, any
other is something on the floor.

    layer = ObstacleLayer(scene, FETCH_LASER, OccupancyGrid.clearance_at)
    new = layer.add_scan(pose, ranges)     # the unexplained returns within RANGE, kept (5 cm cells)
    ahead = layer.ahead(pose, heading, length)   # the nearest kept point in the base's swept
                                           # corridor along `heading`: its distance beyond the
                                           # base's front (m), or None
    grid = layer.grid(static_grid)         # the planner's grid with the kept points as obstacles
    layer.clear()                          # forget (before looking again, when waiting)
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.body.sensors import LaserSpec, beam_angles
from breakfast_cli.body.spec import BASE_RADIUS

# A return this close to the map's walls or marked tables is the house: the belief's error
# (a few cm on the robot's own map) and a person's marks (3 cm, 1 sigma) together, with room.
EXPLAINED = 0.2
RANGE = 3.0  # m: returns further than this are left to later scans (move_base: obstacle_range 2.5-3)
CELL = 0.05  # m, the layer's cells (the map's resolution)
SIDE_MARGIN = 0.08  # m each side of the base's swept corridor (the planner's margin)
MIN_POINTS = 3  # kept cells in the corridor before it counts as blocked (one stray return is noise)


class ObstacleLayer:
    def __init__(self, scene, spec: LaserSpec, clearance_at):
        """`clearance_at(scene, x, y)`: the distance from a point to the map's walls and marked
        tables (robot/navigation.OccupancyGrid.clearance_at)."""
        self.scene, self.spec = scene, spec
        self.angles = beam_angles(spec)
        self._clear_at = lambda x, y: clearance_at(scene, x, y)
        self.cells: set[tuple[int, int]] = set()

    def clear(self) -> None:
        self.cells.clear()

    def add_scan(self, pose, ranges) -> int:
        r = np.asarray(ranges, float)
        ok = np.isfinite(r) & (r >= self.spec.min_range) & (r < min(self.spec.max_range, RANGE))
        if not ok.any():
            return 0
        x, y, t = pose
        ox, oy = x + math.cos(t) * self.spec.mount_x, y + math.sin(t) * self.spec.mount_x
        a = t + self.angles[ok]
        px, py = ox + r[ok] * np.cos(a), oy + r[ok] * np.sin(a)
        new = 0
        for cx, cy in {(int(math.floor(u / CELL)), int(math.floor(v / CELL))) for u, v in zip(px, py)}:
            if (cx, cy) in self.cells:
                continue
            if self._clear_at((cx + 0.5) * CELL, (cy + 0.5) * CELL) < EXPLAINED:
                continue
            self.cells.add((cx, cy))
            new += 1
        return new

    def points(self) -> np.ndarray:
        if not self.cells:
            return np.zeros((0, 2))
        return (np.array(sorted(self.cells), float) + 0.5) * CELL

    def ahead(self, pose, heading: float, length: float):
        """Distance from the base's front edge to the nearest kept point in its corridor ahead
        (at most `length` beyond the centre), or None when fewer than MIN_POINTS lie there."""
        pts = self.points()
        if not len(pts):
            return None
        c, s = math.cos(heading), math.sin(heading)
        dx, dy = pts[:, 0] - pose[0], pts[:, 1] - pose[1]
        along, lateral = c * dx + s * dy, -s * dx + c * dy
        inside = (along > 0.0) & (along < length + BASE_RADIUS) & (np.abs(lateral) < BASE_RADIUS + SIDE_MARGIN)
        if inside.sum() < MIN_POINTS:
            return None
        # the base is a disc: a point beside the centre line meets its rim before its front
        rim = np.sqrt(np.maximum(BASE_RADIUS ** 2 - np.minimum(np.abs(lateral[inside]), BASE_RADIUS) ** 2, 0.0))
        return float(max(0.0, np.min(along[inside] - rim)))

    def grid(self, static):
        """The planner's grid (robot/navigation.OccupancyGrid) with the kept points as obstacles."""
        pts = self.points()
        if not len(pts):
            return static
        nx, ny = static.clearance.shape
        xs = static.origin[0] + (np.arange(nx) + 0.5) * static.res
        ys = static.origin[1] + (np.arange(ny) + 0.5) * static.res
        clearance = static.clearance.copy()
        for px, py in pts:
            clearance = np.minimum(clearance, np.hypot(xs[:, None] - px, ys[None, :] - py))
        return type(static)(clearance, static.origin, static.res, static.inflate)


def ahead_free(grid, a, b) -> bool:
    """Whether the straight way from a to b is clear on `grid` (the planner's line check)."""
    return bool(grid.line_free(a, b))
