"""A marked table measured from the robot's own depth: the height of its top and its near edge.

    table, facts = measure_table(frame, marked, base_xy)   # None, facts when too little was seen
    look_point(marked, base_xy), end_point(marked, base_xy, +-1)   # where to look first, then at an end
    slid(table, base_xy, facts["edge_slide_m"])             # moved along its near edge

A site's tables are marked by a person (breakfast_cli.house.site): centre, size and yaw to a few
centimetres and degrees, the height off a tape measure.  Before it grasps from or places on a
table, the robot looks at it and measures, as a Fetch would fit the table's plane in its head
camera's cloud before a pick:

- the top's height: the densest 5 mm band of depth points over the marked footprint (widened
  by WIDEN) within SEARCH of the marked height, refined to the median of the points within
  BAND of it (objects on the table stand above it and are a small part of its area);
- the near edge, the one facing the robot: a line fitted to the outermost top point of each
  EDGE_BIN along it, in the marked table's frame (its offset where it crosses the table's
  centre line, and its direction);
- the near edge's ends, where the image shows them (the marked corner well inside the frame):
  where the top's points end along it (their EDGE_PERCENTILE-th percentile).
  The centre and yaw are moved so the marked rectangle's near edge (and its ends, when seen)
  lie on the measured ones; the far edges, which the camera sees at a glancing angle if at
  all, keep the marked size.

Too few points (an occluded table, a look that missed it) leave the marks as they were.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from breakfast_cli.body.camera import project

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


def _near_side(marked, base_xy):
    """(along_x, sign): which of the marked table's edges faces the robot at base_xy."""
    c, s = math.cos(marked.yaw), math.sin(marked.yaw)
    bx, by = base_xy[0] - marked.center[0], base_xy[1] - marked.center[1]
    blx, bly = c * bx + s * by, -s * bx + c * by
    along_x = abs(blx) / (marked.size[0] / 2) >= abs(bly) / (marked.size[1] / 2)
    return along_x, 1.0 if (blx if along_x else bly) > 0 else -1.0


def look_point(marked, base_xy, inset: float = 0.2):
    """Where to point the head to measure: on the top, `inset` in from the near edge's middle,
    so the edge and the top behind it are both in view."""
    along_x, sign = _near_side(marked, base_xy)
    half = marked.size[0] / 2 if along_x else marked.size[1] / 2
    d = sign * max(half - inset, 0.0)
    lx, ly = (d, 0.0) if along_x else (0.0, d)
    c, s = math.cos(marked.yaw), math.sin(marked.yaw)
    return (marked.center[0] + c * lx - s * ly, marked.center[1] + s * lx + c * ly, marked.size[2])


def end_point(marked, base_xy, end: float, inset: float = 0.12):
    """Where to point the head to see one end (end = -1 or 1) of the near edge."""
    along_x, sign = _near_side(marked, base_xy)
    half, side = (marked.size[0] / 2, marked.size[1] / 2) if along_x else (marked.size[1] / 2, marked.size[0] / 2)
    a, b = sign * max(half - inset, 0.0), end * max(side - inset, 0.0)
    lx, ly = (a, b) if along_x else (b, a)
    c, s = math.cos(marked.yaw), math.sin(marked.yaw)
    return (marked.center[0] + c * lx - s * ly, marked.center[1] + s * lx + c * ly, marked.size[2])


def slid(table, base_xy, slide: float):
    """The table moved `slide` m along its near edge (its ends as measured)."""
    along_x, _ = _near_side(table, base_xy)
    mx, my = (0.0, slide) if along_x else (slide, 0.0)
    c, s = math.cos(table.yaw), math.sin(table.yaw)
    return dataclasses.replace(table, center=(table.center[0] + c * mx - s * my, table.center[1] + s * mx + c * my))


def _in_view(frame, marked, pts_local, height) -> bool:
    """Whether these points of the marked table's top (its own frame) are well inside the image."""
    c, s = math.cos(marked.yaw), math.sin(marked.yaw)
    lx, ly = pts_local[:, 0], pts_local[:, 1]
    world = np.stack([marked.center[0] + c * lx - s * ly, marked.center[1] + s * lx + c * ly,
                      np.full(len(lx), height)], axis=1)
    uvz = project(frame.pose, frame.intrinsics, world)
    w, h = frame.intrinsics.width, frame.intrinsics.height
    return bool(np.all(uvz[:, 2] > 0.1) and np.all((uvz[:, 0] > 8) & (uvz[:, 0] < w - 8) & (uvz[:, 1] > 8)
                                                     & (uvz[:, 1] < h - 8)))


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
    along_x, sign = _near_side(marked, base_xy)
    across, along, half = (lx, ly, hx) if along_x else (ly, lx, hy)
    side = hy if along_x else hx  # half the near edge's length
    edge_pts = np.array([[sign * half, d] for d in (-0.15, 0.0, 0.15)])
    seen = _in_view(frame, marked, edge_pts if along_x else edge_pts[:, ::-1], height)
    facts["near_edge_seen"] = seen
    turn, edge, shift = 0.0, sign * half, 0.0
    if seen:
        rough = float(np.percentile(sign * across, 100 - EDGE_PERCENTILE)) * sign
        # the near edge: the outermost top point in each bin along it, a least-squares line; its
        # offset where it crosses the table's centre line (a turned table's corners stick out)
        k = np.floor(along / EDGE_BIN).astype(int)
        order = np.lexsort((-sign * across, k))
        first = np.ones(len(order), bool)
        first[1:] = k[order][1:] != k[order][:-1]
        ea, ec = along[order][first], across[order][first]
        keep = np.abs(ec - rough) < 0.05
        edge = rough
        if keep.sum() >= 8:
            slope, edge = np.polyfit(ea[keep], ec[keep], 1)
            turn = math.atan(slope) * (-1.0 if along_x else 1.0)  # the edge's slope in the marked frame
        shift = float(edge) - sign * half  # how far the marked near edge is from the measured one
    # the ends of the near edge, where the camera saw past them (the marked corner well inside
    # the image): the top's points end there, and the table moves along its edge to match
    ends = []
    for end in (-1.0, 1.0):
        corner = np.array([[sign * half, end * side + d] for d in (-0.08, 0.0, 0.08)])
        if _in_view(frame, marked, corner if along_x else corner[:, ::-1], height):
            near = np.abs(across - edge) < 0.25  # the strip along the near edge (what stands on the top is inward)
            if near.sum() >= 50:
                ends.append(float(np.percentile(end * along[near], 100 - EDGE_PERCENTILE)) * end - end * side)
    slide = float(np.mean(ends)) if ends else 0.0
    facts.update({"edge_shift_m": round(shift, 4), "edge_turn_deg": round(math.degrees(turn), 3),
                  "ends_seen": len(ends), "edge_slide_m": round(slide, 4)})
    if abs(shift) > MAX_SHIFT or abs(turn) > MAX_TURN or abs(slide) > MAX_SHIFT:
        return dataclasses.replace(marked, size=(marked.size[0], marked.size[1], height)), facts
    mx, my = (shift, slide) if along_x else (slide, shift)
    centre = (marked.center[0] + c * mx - s * my, marked.center[1] + s * mx + c * my)
    return dataclasses.replace(marked, center=centre, yaw=marked.yaw + turn,
                               size=(marked.size[0], marked.size[1], height)), facts
