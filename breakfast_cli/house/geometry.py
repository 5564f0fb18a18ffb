"""The fixed furniture of a household as boxes: what the world builds and what the robot's map holds.

Both sides use this one description, so the robot's map (as SLAM would give it) and the
simulated building agree by construction; nothing here knows where any object is.

    table_boxes(table) -> [(half_extents, centre in the table frame)]   # top and four legs
    wall_boxes(scene)  -> [(half_extents, centre in the world)]
    room_cells(room, resolution) -> (gx, gy, distance to the nearest wall, origin)   # planners' grids
"""

from __future__ import annotations

import numpy as np

TABLE_TOP_THICKNESS = 0.03
LEG = 0.05  # square table legs, 5 cm
WALL_HEIGHT = 2.4
WALL_THICKNESS = 0.1


def table_boxes(t) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
    sx, sy, h = t.size
    boxes = [((sx / 2, sy / 2, TABLE_TOP_THICKNESS / 2), (0.0, 0.0, h - TABLE_TOP_THICKNESS / 2))]
    leg_h = h - TABLE_TOP_THICKNESS
    for ix in (-1, 1):
        for iy in (-1, 1):
            boxes.append(((LEG / 2, LEG / 2, leg_h / 2), (ix * (sx / 2 - LEG), iy * (sy / 2 - LEG), leg_h / 2)))
    return boxes


def wall_boxes(scene) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
    rx, ry = scene.room
    t, h = WALL_THICKNESS, WALL_HEIGHT
    return [((t / 2, ry / 2 + t, h / 2), (rx / 2 + t / 2, 0.0, h / 2)),
            ((t / 2, ry / 2 + t, h / 2), (-rx / 2 - t / 2, 0.0, h / 2)),
            ((rx / 2, t / 2, h / 2), (0.0, ry / 2 + t / 2, h / 2)),
            ((rx / 2, t / 2, h / 2), (0.0, -ry / 2 - t / 2, h / 2))]


def room_cells(room, resolution: float):
    """The centres of a grid of `resolution` over the room's floor, each one's distance to the
    nearest wall, and the grid's origin (its lower corner): what the planners' grids start from."""
    rx, ry = room
    nx, ny = int(round(rx / resolution)), int(round(ry / resolution))
    origin = (-rx / 2, -ry / 2)
    xs = origin[0] + (np.arange(nx) + 0.5) * resolution
    ys = origin[1] + (np.arange(ny) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    walls = np.minimum.reduce([gx + rx / 2, rx / 2 - gx, gy + ry / 2, ry / 2 - gy])
    return gx, gy, walls, origin
