"""The floor map a planar laser sees: the household's walls and table legs as 2-D rectangles.

This is the map the robot localises against (what a SLAM run would have drawn on a real
Fetch), computed from the scene file alone; no physics, no pybullet.  The geometry must match
the PyBullet world exactly, so the constants below are the ones the world builder uses.

NOTE for the world/robot split: these constants are the single source of truth; the world
builder (sim/world.py, soon world/) should import LEG, WALL_THICKNESS and TABLE_TOP_THICKNESS
from here rather than define its own (tests/test_localisation.py checks they still agree).

    obstacles = laser_obstacles(scene)             # [(cx, cy, hx, hy, yaw), ...] in the world frame
    occ, origin = rasterise(obstacles, 0.025, map_bounds(scene))
    occ, origin = floor_grid(scene, 0.025)          # the same, solid beyond the walls (the localiser's map)
    ranges = cast_rays(occ, origin, 0.025, (x, y), angles, max_range)   # a ray caster on the raster
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.house.scene import Scene

from breakfast_cli.house.geometry import LEG, TABLE_TOP_THICKNESS, WALL_THICKNESS  # noqa: E402 - the world's own

Rect = tuple[float, float, float, float, float]  # centre x, centre y, half x, half y, yaw


def wall_rects(scene: Scene) -> list[Rect]:
    """The four walls just outside the room's [-rx/2, rx/2] x [-ry/2, ry/2] (as the world builds them)."""
    rx, ry = scene.room
    t = WALL_THICKNESS
    return [(rx / 2 + t / 2, 0.0, t / 2, ry / 2 + t, 0.0),
            (-rx / 2 - t / 2, 0.0, t / 2, ry / 2 + t, 0.0),
            (0.0, ry / 2 + t / 2, rx / 2, t / 2, 0.0),
            (0.0, -ry / 2 - t / 2, rx / 2, t / 2, 0.0)]


def laser_obstacles(scene: Scene, height: float | None = None) -> list[Rect]:
    """What a horizontal laser plane cuts: the walls and every table's four legs.

    With `height` (the laser's height above the floor), a table whose top's underside is at
    or below that height is seen as its whole footprint instead of its legs.
    """
    rects = wall_rects(scene)
    for t in scene.tables.values():
        sx, sy, h = t.size
        c, s = math.cos(t.yaw), math.sin(t.yaw)
        if height is not None and h - TABLE_TOP_THICKNESS <= height:
            rects.append((t.center[0], t.center[1], sx / 2, sy / 2, t.yaw))
            continue
        for ix in (-1, 1):
            for iy in (-1, 1):
                lx, ly = ix * (sx / 2 - LEG), iy * (sy / 2 - LEG)
                rects.append((t.center[0] + c * lx - s * ly, t.center[1] + s * lx + c * ly, LEG / 2, LEG / 2, t.yaw))
    return rects


def map_bounds(scene: Scene, margin: float = 0.5) -> tuple[float, float, float, float]:
    """(xmin, ymin, xmax, ymax): the room, its walls and a margin."""
    rx, ry = scene.room
    return (-rx / 2 - WALL_THICKNESS - margin, -ry / 2 - WALL_THICKNESS - margin,
            rx / 2 + WALL_THICKNESS + margin, ry / 2 + WALL_THICKNESS + margin)


def rasterise(obstacles, resolution: float, bounds) -> tuple[np.ndarray, tuple[float, float]]:
    """Occupancy grid (bool, indexed [i along x, j along y]) whose cell centres lie inside an
    obstacle rectangle, and the grid's origin (world xy of cell (0, 0)'s lower corner)."""
    xmin, ymin, xmax, ymax = bounds
    nx = int(math.ceil((xmax - xmin) / resolution))
    ny = int(math.ceil((ymax - ymin) / resolution))
    xs = xmin + (np.arange(nx) + 0.5) * resolution
    ys = ymin + (np.arange(ny) + 0.5) * resolution
    occ = np.zeros((nx, ny), dtype=bool)
    for cx, cy, hx, hy, yaw in obstacles:
        # only the window of cells the rectangle can reach
        r = math.hypot(hx, hy)
        i0, i1 = np.searchsorted(xs, [cx - r, cx + r])
        j0, j1 = np.searchsorted(ys, [cy - r, cy + r])
        if i0 >= i1 or j0 >= j1:
            continue
        gx, gy = np.meshgrid(xs[i0:i1] - cx, ys[j0:j1] - cy, indexing="ij")
        c, s = math.cos(yaw), math.sin(yaw)
        lx, ly = c * gx + s * gy, -s * gx + c * gy
        occ[i0:i1, j0:j1] |= (np.abs(lx) <= hx) & (np.abs(ly) <= hy)
    return occ, (xmin, ymin)


def floor_grid(scene: Scene, resolution: float, height: float | None = None):
    """The map as a SLAM run draws it from inside the room: the laser's obstacles rasterised,
    and everything beyond the walls' inner faces solid (the back of a wall is never seen).
    Returns (occupancy, origin) like `rasterise`."""
    occ, origin = rasterise(laser_obstacles(scene, height), resolution, map_bounds(scene))
    rx, ry = scene.room
    xs = origin[0] + (np.arange(occ.shape[0]) + 0.5) * resolution
    ys = origin[1] + (np.arange(occ.shape[1]) + 0.5) * resolution
    occ |= (np.abs(xs)[:, None] > rx / 2) | (np.abs(ys)[None, :] > ry / 2)
    return occ, origin


def cast_rays(occupancy: np.ndarray, origin, resolution: float, xy, angles, max_range: float,
              step: float | None = None) -> np.ndarray:
    """Range to the first occupied cell along each world-frame angle from xy (max_range if none).

    Marches every ray in steps of a quarter cell (all rays at once), so a range is good to
    about half a cell.
    """
    step = step or resolution / 4
    angles = np.asarray(angles, float)
    # nothing on the grid lies further than its diagonal
    reach = min(max_range, resolution * math.hypot(*occupancy.shape))
    dists = np.arange(step, reach + step, step)
    px = xy[0] + np.outer(np.cos(angles), dists)
    py = xy[1] + np.outer(np.sin(angles), dists)
    i = np.floor((px - origin[0]) / resolution).astype(np.int64)
    j = np.floor((py - origin[1]) / resolution).astype(np.int64)
    inside = (i >= 0) & (i < occupancy.shape[0]) & (j >= 0) & (j < occupancy.shape[1])
    hit = np.zeros_like(inside)
    hit[inside] = occupancy[i[inside], j[inside]]
    first = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), dists[first] - step / 2, max_range)
