"""The robot's obstacle map of its tables: voxels from its own depth, ray-cleared.

Everything the depth camera sees on or above a table top that no recognised catalog object
explains (a distractor, a neighbour it did not recognise, the part of a bottle the detector
missed) becomes an obstacle for the arm, in the manner of MoveIt's occupancy map monitor
feeding an OctoMap (Hornung et al. 2013, "OctoMap: an efficient probabilistic 3D mapping
framework based on octrees"):

- RESOLUTION 1 cm voxels over each table's footprint (plus EDGE_PAD), from the table top to
  HEIGHT above it, one dense grid per table (a table-top is small: a dense grid is simpler
  and faster here than an octree, with the same answers);
- each voxel keeps a log-odds of being occupied: a depth point inside it is a hit (HIT), a
  depth ray that passes through it and ends at least CLEAR_BEYOND farther is a miss (MISS),
  clamped to [L_MIN, L_MAX] (OctoMap's own defaults: hit 0.7 and miss 0.4 probabilities,
  clamping 0.12 / 0.97); a voxel is an obstacle above L_OCC;
- the miss update is done by projecting each known voxel into the depth image, as MoveIt's
  depth-image octomap updater does, rather than by walking every ray: a voxel whose pixel
  reads farther than the voxel is free space the camera has seen through;
- points within a recognised object's bounds (its catalog size, EXPLAIN_PAD wider) are left
  out: that object is in the planning scene already, as a proxy, and the one the robot is
  about to grasp must not block its own fingers; the held object's region is cleared
  (`clear_object`) while it is in the hand.

The map is in the robot's map frame and built with the camera pose the robot BELIEVES; it
never sees a body or a true pose.

    omap = ObstacleMap(scene)
    omap.integrate(frame, explained=[(xyz, radius, height), ...])   # one look
    omap.clear_object(xyz, radius, height)       # the grasped object's own voxels
    omap.hits(points_world) -> bool array        # which points lie in an (inflated) obstacle
    omap.count_in_box(centre, half, yaw) -> int  # obstacle voxels inside an oriented box
    omap.occupied_points(table=None) -> N x 3    # obstacle voxel centres (for tests, views)
    omap.unknown_fraction(table) -> float        # share of the table top never seen
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

RESOLUTION = 0.01  # m
HEIGHT = 0.36  # m above the table top that is mapped
FLOOR = 0.018  # m: points lower than this above the top are the table itself (depth noise)
EDGE_PAD = 0.04  # m beyond the table's edge (things overhanging it)
EXPLAIN_PAD = 0.015  # m: a recognised object's bounds are this much wider (its position error)
CLEAR_BEYOND = 0.025  # m: a ray clears a voxel only when it ends this far behind it
HIT = math.log(0.7 / 0.3)
MISS = math.log(0.4 / 0.6)
L_MIN = math.log(0.12 / 0.88)
L_MAX = math.log(0.97 / 0.03)
L_OCC = 0.0  # log-odds above which a voxel is an obstacle (p > 0.5)
MIN_POINTS = 2  # depth points a voxel needs in one frame to count a hit (a lone pixel is noise)
INFLATE = 1  # voxels of clearance the arm keeps from an obstacle (1 cm)


@dataclass
class TableGrid:
    name: str
    origin: np.ndarray  # world (x, y, z) of voxel (0, 0, 0)'s corner
    logodds: np.ndarray  # nx x ny x nz float32
    seen: np.ndarray  # nx x ny bool: columns the camera has seen (the table top or something on it)

    @property
    def shape(self):
        return self.logodds.shape

    @functools.cached_property
    def reach(self) -> np.ndarray:
        """[lo, hi] corners of the grid's box grown by a voxel: a point outside indexes no voxel."""
        return np.stack([self.origin - RESOLUTION, self.origin + (np.array(self.shape) + 1) * RESOLUTION])

    def index(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(integer voxel indices N x 3, inside mask)."""
        ijk = np.floor((pts - self.origin) / RESOLUTION).astype(np.int64)
        inside = np.all((ijk >= 0) & (ijk < np.array(self.shape)), axis=1)
        return ijk, inside

    def centres(self, ijk: np.ndarray) -> np.ndarray:
        return self.origin + (ijk + 0.5) * RESOLUTION


class ObstacleMap:
    def __init__(self, scene, tables=None):
        self.grids: dict[str, TableGrid] = {}
        for name, t in scene.tables.items():
            if tables is not None and name not in tables:
                continue
            c, s = abs(math.cos(t.yaw)), abs(math.sin(t.yaw))
            hx = (c * t.size[0] + s * t.size[1]) / 2 + EDGE_PAD  # the footprint's axis-aligned box
            hy = (s * t.size[0] + c * t.size[1]) / 2 + EDGE_PAD
            n = (int(math.ceil(2 * hx / RESOLUTION)), int(math.ceil(2 * hy / RESOLUTION)),
                 int(math.ceil(HEIGHT / RESOLUTION)))
            origin = np.array([t.center[0] - hx, t.center[1] - hy, t.size[2]])
            self.grids[name] = TableGrid(name, origin, np.zeros(n, np.float32), np.zeros(n[:2], bool))
        self._inflated: dict[str, np.ndarray] = {}
        self.updates = 0

    # -- building -----------------------------------------------------------------------
    def integrate(self, frame, explained=()) -> int:
        """One depth frame (with the camera pose the robot believes) into the map; `explained`:
        (xyz, radius, height) of recognised objects whose points are left out.  Returns the
        number of voxels that are obstacles afterwards."""
        depth = np.asarray(frame.depth, np.float64)
        intr, pose = frame.intrinsics, frame.pose
        ys, xs = np.nonzero(depth > 0)
        z = depth[ys, xs]
        pc = np.stack([(xs - intr.cx) / intr.fx * z, (ys - intr.cy) / intr.fy * z, z], axis=1)
        pts = pose.to_world(pc)
        for g in self.grids.values():
            self._integrate_grid(g, pts, depth, intr, pose, explained)
        self._inflated.clear()
        self.updates += 1
        return sum(int((g.logodds > L_OCC).sum()) for g in self.grids.values())

    def _integrate_grid(self, g: TableGrid, pts, depth, intr, pose, explained) -> None:
        lo = g.origin
        hi = g.origin + np.array(g.shape) * RESOLUTION
        box = np.all((pts[:, :2] >= lo[:2]) & (pts[:, :2] < hi[:2]), axis=1) & (pts[:, 2] > lo[2] - 0.03) \
            & (pts[:, 2] < hi[2])
        near = pts[box]
        if len(near) == 0:
            return
        ij = np.floor((near[:, :2] - lo[:2]) / RESOLUTION).astype(np.int64)
        g.seen[ij[:, 0], ij[:, 1]] = True  # the table top or something on it was seen here
        above = near[near[:, 2] > lo[2] + FLOOR]
        keep = np.ones(len(above), bool)
        for xyz, radius, height in explained:
            d = np.hypot(above[:, 0] - xyz[0], above[:, 1] - xyz[1])
            keep &= ~((d < radius + EXPLAIN_PAD) & (above[:, 2] < xyz[2] + height / 2 + EXPLAIN_PAD))
        above = above[keep]
        # misses first (what the camera saw through), then hits (what it saw)
        known = np.argwhere(g.logodds != 0.0)
        if len(known):
            c = g.centres(known)
            cam = pose.to_camera(c)
            zc = cam[:, 2]
            front = zc > 0.05
            u = np.full(len(c), -1, np.int64)
            v = np.full(len(c), -1, np.int64)
            u[front] = np.round(cam[front, 0] / zc[front] * intr.fx + intr.cx).astype(np.int64)
            v[front] = np.round(cam[front, 1] / zc[front] * intr.fy + intr.cy).astype(np.int64)
            inimg = front & (u >= 0) & (u < intr.width) & (v >= 0) & (v < intr.height)
            reading = np.zeros(len(c))
            reading[inimg] = depth[v[inimg], u[inimg]]
            through = inimg & (reading > 0) & (reading > zc + CLEAR_BEYOND)
            k = known[through]
            g.logodds[k[:, 0], k[:, 1], k[:, 2]] = np.maximum(g.logodds[k[:, 0], k[:, 1], k[:, 2]] + MISS, L_MIN)
        if len(above):
            ijk, inside = g.index(above)
            ijk = ijk[inside]
            if len(ijk):
                flat = np.ravel_multi_index(ijk.T, g.shape)
                cells, counts = np.unique(flat, return_counts=True)
                cells = cells[counts >= MIN_POINTS]
                a, b, cidx = np.unravel_index(cells, g.shape)
                g.logodds[a, b, cidx] = np.minimum(g.logodds[a, b, cidx] + HIT, L_MAX)

    def clear_object(self, xyz, radius: float, height: float) -> int:
        """Forget the voxels of an object the robot has just taken in its hand (its own points
        must not stay behind as an obstacle).  Returns how many were cleared."""
        n = 0
        for g in self.grids.values():
            occ = np.argwhere(g.logodds > L_OCC)
            if len(occ) == 0:
                continue
            c = g.centres(occ)
            d = np.hypot(c[:, 0] - xyz[0], c[:, 1] - xyz[1])
            sel = occ[(d < radius + EXPLAIN_PAD) & (c[:, 2] < xyz[2] + height / 2 + EXPLAIN_PAD)]
            g.logodds[sel[:, 0], sel[:, 1], sel[:, 2]] = L_MIN
            n += len(sel)
        self._inflated.clear()
        return n

    # -- queries --------------------------------------------------------------------------
    def _occ(self, g: TableGrid) -> np.ndarray:
        """The grid's obstacles grown by INFLATE voxels (the arm's clearance), cached per update."""
        if g.name not in self._inflated:
            occ = g.logodds > L_OCC
            grown = occ.copy()
            for ax in range(3):
                for k in range(1, INFLATE + 1):
                    grown |= np.roll(occ, k, axis=ax) & _not_wrapped(occ.shape, ax, k)
                    grown |= np.roll(occ, -k, axis=ax) & _not_wrapped(occ.shape, ax, -k)
            self._inflated[g.name] = grown
        return self._inflated[g.name]

    def any_obstacles(self) -> bool:
        return any((g.logodds > L_OCC).any() for g in self.grids.values())

    def hits(self, pts, inflated: bool = True) -> np.ndarray:
        """Which world points fall in an obstacle voxel (grown by INFLATE, or as seen)."""
        pts = np.asarray(pts, np.float64).reshape(-1, 3)
        out = np.zeros(len(pts), bool)
        if not len(pts):
            return out
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        for g in self.grids.values():
            # no point within a voxel of this table's grid: none can index into it (a cheap
            # test first; most queries are about one table)
            if (hi < g.reach[0]).any() or (lo > g.reach[1]).any():
                continue
            ijk, inside = g.index(pts)
            if not inside.any():
                continue
            occ = self._occ(g) if inflated else g.logodds > L_OCC
            k = ijk[inside]
            out[inside] |= occ[k[:, 0], k[:, 1], k[:, 2]]
        return out

    def count_in_box(self, centre, half, yaw: float, inflated: bool = True) -> int:
        """Obstacle voxels (grown by INFLATE, or as seen) whose centres lie inside an oriented
        box (yaw about z)."""
        n = 0
        cx, cy, cz = centre
        hx, hy, hz = half
        r = math.hypot(hx, hy)
        c, s = math.cos(yaw), math.sin(yaw)
        for g in self.grids.values():
            lo = np.floor((np.array([cx - r, cy - r, cz - hz]) - g.origin) / RESOLUTION).astype(int)
            hi = np.ceil((np.array([cx + r, cy + r, cz + hz]) - g.origin) / RESOLUTION).astype(int)
            lo = np.maximum(lo, 0)
            hi = np.minimum(hi, np.array(g.shape))
            if np.any(hi <= lo):
                continue
            occ = self._occ(g) if inflated else g.logodds > L_OCC
            sub = occ[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]]
            idx = np.argwhere(sub)
            if len(idx) == 0:
                continue
            p = g.centres(idx + lo)
            dx, dy = p[:, 0] - cx, p[:, 1] - cy
            u, v = c * dx + s * dy, -s * dx + c * dy
            n += int(np.sum((np.abs(u) <= hx) & (np.abs(v) <= hy) & (np.abs(p[:, 2] - cz) <= hz)))
        return n

    def occupied_points(self, table: str | None = None) -> np.ndarray:
        out = []
        for g in self.grids.values():
            if table is None or g.name == table:
                out.append(g.centres(np.argwhere(g.logodds > L_OCC)))
        return np.concatenate(out) if out else np.zeros((0, 3))

    def unknown_fraction(self, table: str) -> float:
        g = self.grids[table]
        return float(1.0 - g.seen.mean())


def _not_wrapped(shape, axis: int, k: int) -> np.ndarray:
    """A mask that drops what np.roll wrapped around the grid's edge."""
    m = np.ones(shape, bool)
    sl = [slice(None)] * 3
    sl[axis] = slice(0, k) if k > 0 else slice(k, None)
    m[tuple(sl)] = False
    return m
