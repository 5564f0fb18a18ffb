"""A map's error against the household's true floor plan (world side: for the report only).

    err = map_error(image, origin, resolution, scene, map_in_world=scene.robot_start)
    # {"surface_distance_m": {"mean", "max"}, "wall_offset_m": {"east", "west", "north", "south",
    #  "mean"}, "alignment": {"dx_m", "dy_m", "rotation_deg"}, "surface_cells": n}

The map's surface cells are its occupied cells that touch a free one (what a laser saw of a wall
or a leg).  `map_in_world` is where the map frame's origin truly is (the dock the mapping run
started from).  Each surface cell's centre is taken into the world and measured against the
true floor plan as the laser's plane cuts it (walls and table legs, drawn at 1 cm):

- surface distance: from the cell's centre to the nearest true surface.  A perfect 5 cm map
  scores up to half a cell's diagonal here, its cells' own coarseness;
- wall offset: for each wall, the mean signed distance of the surface cells along it (those
  nearest that wall, away from the tables) from its true inner face, positive when the map has
  the wall further out.  A cell holds the beam ends that fell in it, so a perfect map's cell
  centres lie within half a cell either side of the face;
- alignment: the rigid motion (small_gicp's point-to-point ICP) that best lays the map's
  surface onto the true one: the map's rotation and shift as a whole.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.house.floor_map import floor_grid

TRUTH_RESOLUTION = 0.01
WALL_BAND = 0.3  # m either side of a wall's face that counts as that wall
TABLE_KEEP_OFF = 0.3  # m: cells this near a table's footprint are its legs, not a wall


def surface_cells(image: np.ndarray, origin, resolution: float) -> np.ndarray:
    """World-frame-free xy (map frame) of the occupied cells with a free 4-neighbour."""
    grid = np.flipud(image).T  # [i along x, j along y]
    occ, free = grid == 0, grid == 254
    near_free = np.zeros_like(free)
    near_free[1:, :] |= free[:-1, :]
    near_free[:-1, :] |= free[1:, :]
    near_free[:, 1:] |= free[:, :-1]
    near_free[:, :-1] |= free[:, 1:]
    ij = np.argwhere(occ & near_free)
    return np.column_stack([origin[0] + (ij[:, 0] + 0.5) * resolution, origin[1] + (ij[:, 1] + 0.5) * resolution])


def _to_world(xy: np.ndarray, pose) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.column_stack([pose[0] + c * xy[:, 0] - s * xy[:, 1], pose[1] + s * xy[:, 0] + c * xy[:, 1]])


def _truth(scene):
    import cv2

    from breakfast_cli.world.laser import FETCH_LASER

    occ, origin = floor_grid(scene, TRUTH_RESOLUTION, height=FETCH_LASER.mount_z)
    inside = cv2.distanceTransform((~occ).astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    outside = cv2.distanceTransform(occ.astype(np.uint8), cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    dist = np.maximum((inside + outside) * TRUTH_RESOLUTION - TRUTH_RESOLUTION / 2, 0.0)
    return occ, origin, dist


def _table_distance(scene, xy: np.ndarray) -> np.ndarray:
    d = np.full(len(xy), np.inf)
    for t in scene.tables.values():
        c, s = math.cos(t.yaw), math.sin(t.yaw)
        dx, dy = xy[:, 0] - t.center[0], xy[:, 1] - t.center[1]
        lx, ly = np.abs(c * dx + s * dy) - t.size[0] / 2, np.abs(-s * dx + c * dy) - t.size[1] / 2
        d = np.minimum(d, np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0)))
    return d


def map_error(image: np.ndarray, origin, resolution: float, scene, map_in_world=(0.0, 0.0, 0.0)) -> dict:
    import small_gicp

    xy = _to_world(surface_cells(image, origin, resolution), map_in_world)
    r = lambda v: round(float(v), 4)  # noqa: E731
    if not len(xy):
        return {"surface_cells": 0}
    occ, t_origin, dist = _truth(scene)
    i = np.clip(((xy[:, 0] - t_origin[0]) / TRUTH_RESOLUTION).astype(int), 0, dist.shape[0] - 1)
    j = np.clip(((xy[:, 1] - t_origin[1]) / TRUTH_RESOLUTION).astype(int), 0, dist.shape[1] - 1)
    d = dist[i, j]
    rx, ry = scene.room
    clear = _table_distance(scene, xy) > TABLE_KEEP_OFF
    walls = {"east": (xy[:, 0] - rx / 2), "west": (-rx / 2 - xy[:, 0]),
             "north": (xy[:, 1] - ry / 2), "south": (-ry / 2 - xy[:, 1])}
    nearest = np.argmin(np.abs(np.stack(list(walls.values()))), axis=0)  # each cell to the wall it is nearest
    offsets = {}
    for k, (name, signed) in enumerate(walls.items()):
        band = clear & (nearest == k) & (np.abs(signed) < WALL_BAND)
        offsets[name] = r(np.mean(signed[band])) if band.any() else None
    seen = [v for v in offsets.values() if v is not None]
    offsets["mean"] = r(np.mean(seen)) if seen else None
    # the true surface as points: the occupied truth cells with a free neighbour
    tij = np.argwhere(occ & (dist <= TRUTH_RESOLUTION))
    truth_xy = np.column_stack([t_origin[0] + (tij[:, 0] + 0.5) * TRUTH_RESOLUTION,
                                t_origin[1] + (tij[:, 1] + 0.5) * TRUTH_RESOLUTION])
    flat = lambda v: np.column_stack([v, np.zeros(len(v))])  # noqa: E731
    res = small_gicp.align(flat(truth_xy), flat(xy), registration_type="ICP", downsampling_resolution=TRUTH_RESOLUTION,
                           max_correspondence_distance=0.2, max_iterations=50)
    m = np.asarray(res.T_target_source)
    return {"surface_cells": int(len(xy)), "surface_distance_m": {"mean": r(d.mean()), "max": r(d.max())},
            "wall_offset_m": offsets,
            "alignment": {"dx_m": r(m[0, 3]), "dy_m": r(m[1, 3]),
                          "rotation_deg": r(math.degrees(math.atan2(m[1, 0], m[0, 0])))}}


def trajectory_error(poses, truth, map_in_world=(0.0, 0.0, 0.0)) -> dict:
    """The SLAM's keyframe poses against the base's true poses then: position (m), heading (deg)."""
    p = _to_world(np.asarray([q[:2] for q in poses], float), map_in_world)
    t = np.asarray([q[:2] for q in truth], float)
    e = np.hypot(*(p - t).T)
    yaw = [abs((a[2] + map_in_world[2] - b[2] + math.pi) % (2 * math.pi) - math.pi) for a, b in zip(poses, truth)]
    r = lambda v: round(float(v), 4)  # noqa: E731
    return {"position_m": {"mean": r(e.mean()), "max": r(e.max())},
            "heading_deg": {"mean": r(math.degrees(np.mean(yaw))), "max": r(math.degrees(max(yaw)))}}
