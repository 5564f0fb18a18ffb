"""A marked table measured from the robot's own depth: the height of its top and its near edge.

    table, facts = measure_table(frame, marked, base_xy)   # None, facts when too little was seen

A site's tables are marked by a person (breakfast_cli.house.site): centre, size and yaw to a few
centimetres and degrees, the height off a tape measure.  Before it grasps from or places on a
table, the robot looks at it and measures, as a Fetch would fit the table's plane in its head
camera's cloud before a pick:

- the top's height: the densest 5 mm band of depth points over the marked footprint (widened
  by WIDEN) within SEARCH of the marked height, refined to the median of the points within
  BAND of it (objects on the table stand above it and are a small part of its area);
- the near edge, the one facing the robot: the top's points in the marked table's frame, the
  edge where they end (their EDGE_PERCENTILE-th percentile across it), and its direction,
  a line fitted to the outermost point of each EDGE_BIN along it.  The centre is moved so the
  marked rectangle's near edge lies on the measured one; the far edges, which the camera sees
  at a glancing angle if at all, keep the marked size.

Too few points (an occluded table, a look that missed it) leave the marks as they were.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

WIDEN, SEARCH, BAND = 0.15, 0.08, 0.01  # m
EDGE_PERCENTILE, EDGE_BIN, MIN_POINTS = 1.0, 0.02, 400
MAX_SHIFT, MAX_TURN = 0.15, math.radians(8.0)  # larger corrections are taken for a wrong look


def _cloud(frame) -> np.ndarray:
    """The frame's depth pixels as points in the map, by the camera pose the robot believed."""
    intr = frame.intrinsics
    v, u = np.nonzero(frame.depth > 0)
    z = frame.depth[v, u].astype(np.float64)
    pc = np.stack([(u - intr.cx) / intr.fx * z, (v - intr.cy) / intr.fy * z, z], axis=1)
    return frame.pose.to_world(pc)


def measure_table(frame, marked, base_xy):
    """(the table as measured, or None; what was measured) from one frame looking at it."""
    pts = _cloud(frame)
    c, s = math.cos(marked.yaw), math.sin(marked.yaw)
    dx, dy = pts[:, 0] - marked.center[0], pts[:, 1] - marked.center[1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    hx, hy = marked.size[0] / 2, marked.size[1] / 2
    over = (np.abs(lx) < hx + WIDEN) & (np.abs(ly) < hy + WIDEN) & (np.abs(pts[:, 2] - marked.size[2]) < SEARCH)
    facts = {"points": int(over.sum())}
    if facts["points"] < MIN_POINTS:
        return None, facts
    z = pts[over, 2]
    bins = np.floor((z - (marked.size[2] - SEARCH)) / 0.005).astype(int)
    mode = np.bincount(bins).argmax()
    z0 = marked.size[2] - SEARCH + (mode + 0.5) * 0.005
    on_top = over & (np.abs(pts[:, 2] - z0) < BAND)
    height = float(np.median(pts[on_top, 2]))
    facts["height_m"] = round(height, 4)
    lx, ly = lx[on_top], ly[on_top]
    if len(lx) < MIN_POINTS:
        return None, facts
    # the edge facing the robot: the side its base is beyond, relative to the table's size
    bx, by = base_xy[0] - marked.center[0], base_xy[1] - marked.center[1]
    blx, bly = c * bx + s * by, -s * bx + c * by
    along_x = abs(blx) / hx >= abs(bly) / hy  # the near edge is normal to the table's x axis
    across, along, half = (lx, ly, hx) if along_x else (ly, lx, hy)
    sign = 1.0 if (blx if along_x else bly) > 0 else -1.0
    edge = float(np.percentile(sign * across, 100 - EDGE_PERCENTILE)) * sign
    shift = edge - sign * half  # how far the marked near edge is from the measured one
    # the edge's direction: the outermost point in each bin along it, a least-squares line
    k = np.floor(along / EDGE_BIN).astype(int)
    order = np.lexsort((-sign * across, k))
    first = np.ones(len(order), bool)
    first[1:] = k[order][1:] != k[order][:-1]
    ea, ec = along[order][first], across[order][first]
    keep = np.abs(ec - edge) < 0.03
    turn = 0.0
    if keep.sum() >= 8:
        slope = np.polyfit(ea[keep], ec[keep], 1)[0]
        turn = math.atan(slope) * (-1.0 if along_x else 1.0)  # the edge's slope in the marked frame
    facts.update({"edge_shift_m": round(shift, 4), "edge_turn_deg": round(math.degrees(turn), 3)})
    if abs(shift) > MAX_SHIFT or abs(turn) > MAX_TURN:
        return dataclasses.replace(marked, size=(marked.size[0], marked.size[1], height)), facts
    mx, my = (shift, 0.0) if along_x else (0.0, shift)
    centre = (marked.center[0] + c * mx - s * my, marked.center[1] + s * mx + c * my)
    return dataclasses.replace(marked, center=centre, yaw=marked.yaw + turn,
                               size=(marked.size[0], marked.size[1], height)), facts
