"""Where to look next, what the looks agree on, and which objects look alike.

A look from the table's approach pose can miss an object hidden behind a taller one, at
the table's far end, or standing against its look-alike so that the two read as one.  The
robot then looks again from elsewhere: first other head poses (the executor's scan), then
another base pose along the table, chosen as a next-best view: the candidate stage pose
from which the most of the table top it has NOT yet seen, or seen only as unexplained
obstacles (from its own obstacle map, breakfast_cli.robot.occupancy), lies within a close,
straight-ahead view.

    cands = base_view_candidates(table, nav)              # stage poses along the table edge
    pose = next_best_view(omap, table, cands, visited)    # or None when nothing new is left
    fused = FusedDetections(); fused.add(dets, view)      # per table, across views and looks
    fused.best(label) -> Track | None; fused.decide(label, rivals) -> (Track, margin)
    lookalikes(catalog, item) -> [names]                  # same shape and size (milk/juice)

Nothing here reads the world: it works on the robot's detections and its own map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

LATERAL_OFFSETS = (-0.45, -0.25, 0.25, 0.45)  # m along the table edge from its approach pose
VIEW_HALF_WIDTH = 0.30  # m either side of a base view's line that it sees close and square on
VISITED_RADIUS = 0.12  # m: a candidate this near a base pose already looked from is no news
UNSEEN_WEIGHT = 1.0  # a never-seen column of the table top ...
CLUTTER_WEIGHT = 0.5  # ... counts more than one seen only as an unexplained obstacle
FUSE_RADIUS = 0.05  # m: detections this close in two views are one object
LOOKALIKE_SIZE_TOL = 0.01  # m per dimension: objects of one shape this alike in size ...
LOOKALIKE_COLOUR_TOL = 0.2  # ... and colour (RGB distance, 0-1 units) look alike
DECIDE_MARGIN = 0.30  # the wanted label's share of the votes must beat a look-alike's by this


def competes(d, obj) -> bool:
    """Whether detection `d` may stand for catalog object `obj` or compete with it: any
    catalog label does; an "unknown" one (none of the detector's objects) only when it was
    seen whole (not `partial`: its foot hidden by what stands in front, so the detector
    could not tell) and its measured size fits `obj` (a look-alike of its size and shape, not
    two things touching that read as one wide blob)."""
    from breakfast_cli.perception.detection import UNKNOWN
    from breakfast_cli.perception.detector import size_fits

    if d.label != UNKNOWN:
        return True
    if getattr(d, "partial", False):
        return False
    return size_fits(obj.size, getattr(d, "top_height", None), getattr(d, "top_width", None))


def lookalikes(catalog, item: str) -> list[str]:
    """Catalog objects of the same shape, size and colour as `item` (what a detector confuses with it)."""
    return catalog.lookalikes(item, LOOKALIKE_SIZE_TOL, LOOKALIKE_COLOUR_TOL)


def side_approaches(table, nav) -> list[tuple[float, float, float]]:
    """Stage poses facing the middle of each side of the table other than its approach side
    (its back, its ends), at the approach pose's distance from that edge, kept only where the
    base fits on the floor map: the sides a robot can look from (a side against a wall or
    another table has none)."""
    from breakfast_cli.robot.navigation import OccupancyGrid

    ax, ay, yaw = table.approach
    fx, fy = math.cos(yaw), math.sin(yaw)
    # the table's half extents along the approach heading and across it
    c, s_ = math.cos(yaw - table.yaw), math.sin(yaw - table.yaw)
    half_along = abs(c) * table.size[0] / 2 + abs(s_) * table.size[1] / 2
    half_across = abs(s_) * table.size[0] / 2 + abs(c) * table.size[1] / 2
    gap = (table.center[0] - ax) * fx + (table.center[1] - ay) * fy - half_along  # approach pose to its edge
    out = []
    # back: beyond the far edge, facing back toward the approach side; ends: beyond either end
    for ux, uy, half in ((fx, fy, half_along), (-fy, fx, half_across), (fy, -fx, half_across)):
        d = half + gap
        x, y = table.center[0] + ux * d, table.center[1] + uy * d
        if OccupancyGrid.clearance_at(nav.scene, x, y) > nav.grid.inflate:
            out.append((x, y, math.atan2(-uy, -ux)))
    return out


def base_view_candidates(table, nav) -> list[tuple[float, float, float]]:
    """Stage poses (the table's approach distance and heading) slid along its edge, then the
    middle of every other side it can reach (side_approaches), kept only where the base fits
    on the floor map."""
    from breakfast_cli.robot.navigation import OccupancyGrid

    ax, ay, yaw = table.approach
    fx, fy = math.cos(yaw), math.sin(yaw)
    out = []
    for d in LATERAL_OFFSETS:
        x, y = ax - fy * d, ay + fx * d
        if OccupancyGrid.clearance_at(nav.scene, x, y) > nav.grid.inflate:
            out.append((x, y, yaw))
    return out + side_approaches(table, nav)


def view_gain(omap, table, pose) -> float:
    """How much of the table top a base pose would newly explain: never-seen columns and
    columns holding unexplained obstacles, within VIEW_HALF_WIDTH of its line of sight."""
    g = omap.grids.get(table.name)
    if g is None:
        return 0.0
    nx, ny = g.seen.shape
    xs = g.origin[0] + (np.arange(nx) + 0.5) * 0.01
    ys = g.origin[1] + (np.arange(ny) + 0.5) * 0.01
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    # only the table top itself (not the grid's padding beyond its edge)
    c, s = math.cos(-table.yaw), math.sin(-table.yaw)
    lx = c * (gx - table.center[0]) - s * (gy - table.center[1])
    ly = s * (gx - table.center[0]) + c * (gy - table.center[1])
    on_top = (np.abs(lx) < table.size[0] / 2) & (np.abs(ly) < table.size[1] / 2)
    yaw = pose[2]
    lat = (gx - pose[0]) * -math.sin(yaw) + (gy - pose[1]) * math.cos(yaw)
    near = on_top & (np.abs(lat) < VIEW_HALF_WIDTH)
    clutter = (g.logodds > 0.0).any(axis=2)
    return float(UNSEEN_WEIGHT * np.sum(near & ~g.seen) + CLUTTER_WEIGHT * np.sum(near & clutter))


def next_best_view(omap, table, candidates, visited) -> tuple | None:
    """The candidate base pose with the most to see that has not been looked from yet."""
    best, best_gain = None, 0.0
    for pose in candidates:
        if any(math.dist(pose[:2], v[:2]) < VISITED_RADIUS for v in visited):
            continue
        gain = view_gain(omap, table, pose)
        if gain > best_gain:
            best, best_gain = pose, gain
    return best


@dataclass
class Track:
    """One place on a table where something was detected, over the views that saw it: every
    detection there (its observations), and what they say about what stands there, counting
    only those its map's focus admits (FusedDetections.focus)."""

    position: np.ndarray
    obs: list = field(default_factory=list)  # (view, detection), oldest first
    admit: object = None  # detection -> bool: which observations count (None: all)

    def _counted(self):
        return [(v, d) for v, d in self.obs if self.admit is None or self.admit(d)]

    @property
    def votes(self) -> dict:
        """label -> summed detection scores of the counted observations."""
        out: dict = {}
        for _, d in self._counted():
            out[d.label] = out.get(d.label, 0.0) + float(d.score)
        return out

    @property
    def views(self) -> set:
        return {v for v, _ in self._counted()}

    @property
    def weight(self) -> float:
        return float(sum(float(d.score) for _, d in self._counted()))

    @property
    def last(self):
        """The latest counted detection of it (any label), or None."""
        c = self._counted()
        return c[-1][1] if c else None

    @property
    def last_by_label(self) -> dict:
        """label -> (view, detection): its latest counted detection with that label."""
        return {d.label: (v, d) for v, d in self._counted()}

    @property
    def fused_position(self) -> np.ndarray:
        """The score-weighted mean of the counted observations' positions (all, if none counts)."""
        c = self._counted() or self.obs
        w = np.array([float(d.score) for _, d in c])
        pts = np.array([d.position for _, d in c], float)
        return (pts * w[:, None]).sum(axis=0) / w.sum() if w.sum() > 0 else pts[-1]

    def share(self, label: str) -> float:
        votes = self.votes
        total = sum(votes.values())
        return votes.get(label, 0.0) / total if total > 0 else 0.0

    @property
    def confidence(self) -> float:
        """Mean score over the views that saw it (a one-view track is as good as its detection)."""
        return self.weight / max(1, len(self.views))


class FusedDetections:
    """Detections of one table fused across views (the robot's object map of that table): a
    track per place, its observations by view.  The executor keeps one per table for a whole
    setup, across looks and attempts: a later look starts from what earlier ones saw, and
    places it has since emptied (what it picked up, what an empty grasp may have pushed) are
    forgotten.

        fused.add(dets, view, frame=None)   # one view's detections (and its frame, kept while used)
        fused.focus(admit)                  # count only the detections admit(d) accepts
        fused.decide(label, rivals, exclude) -> (Track, margin)
        fused.forget_near(xy)               # the place is empty now
    """

    def __init__(self):
        self.tracks: list[Track] = []
        self.frames: dict = {}  # view -> frame, for the views some track's observations came from
        self.admit = None

    def focus(self, admit) -> None:
        """Count only the observations admit(detection) accepts (what may be or compete with
        the object now looked for; None: all), in every track, old and new."""
        self.admit = admit
        for t in self.tracks:
            t.admit = admit

    def add(self, dets, view: int, frame=None) -> None:
        for d in dets:
            if d.position is None:
                continue
            pos = np.asarray(d.position, float)
            near = [t for t in self.tracks if math.dist(t.position[:2], pos[:2]) < FUSE_RADIUS]
            t = min(near, key=lambda t: math.dist(t.position[:2], pos[:2])) if near else None
            if t is None:
                t = Track(pos.copy(), admit=self.admit)
                self.tracks.append(t)
            w = sum(float(x.score) for _, x in t.obs)
            t.position = (t.position * w + pos * d.score) / (w + d.score) if w + d.score > 0 else pos
            t.obs.append((view, d))
        if frame is not None:
            self.frames[view] = frame
        self._drop_unused_frames()

    def forget_near(self, xy, radius: float = FUSE_RADIUS) -> int:
        """Forget the tracks within `radius` of `xy` (what stood there was taken or disturbed);
        returns how many."""
        keep = [t for t in self.tracks if math.dist(t.position[:2], xy[:2]) >= radius]
        gone = len(self.tracks) - len(keep)
        self.tracks = keep
        self._drop_unused_frames()
        return gone

    def _drop_unused_frames(self) -> None:
        """Keep the frames of each track's latest detection per label only (what a pick
        estimates the object's yaw from)."""
        used = {v for t in self.tracks for v, _ in {d.label: (v, d) for v, d in t.obs}.values()}
        for v in [v for v in self.frames if v not in used]:
            del self.frames[v]

    def candidates(self, label: str) -> list[Track]:
        return [t for t in self.tracks if label in t.votes]

    def decide(self, label: str, rivals=(), exclude=()) -> tuple[Track | None, float]:
        """The track most likely to be `label` and its margin over the strongest competing
        label seen at the same place, catalog or not (a look-alike, another object, or
        "unknown": none of the detector's objects): share(label) - share(competitor).
        `rivals` (catalog look-alikes) are competitors like any other label; they are named for
        the callers that know them.  Places in `exclude` (where a closer look saw something
        else) are passed over."""
        best, best_key = None, None
        for t in self.candidates(label):
            if any(math.dist(t.position[:2], x[:2]) < FUSE_RADIUS for x in exclude):
                continue
            votes = t.votes
            margin = t.share(label) - max([t.share(r) for r in set(votes) | set(rivals) if r != label] + [0.0])
            key = (margin, votes[label])
            if best_key is None or key > best_key:
                best, best_key = t, key
        return best, (best_key[0] if best_key else 0.0)

    @staticmethod
    def competitor(track: Track, label: str) -> str | None:
        """The strongest other label voted for at a track, or None."""
        others = {k: v for k, v in track.votes.items() if k != label}
        return max(sorted(others), key=others.get) if others else None


def sight_blocked(omap, eye, target, stop_short: float = 0.05, step: float = 0.005) -> int:
    """Obstacle voxels (as seen) on the line of sight from `eye` to `target`, stopping
    `stop_short` before it (the object's own surface): how hidden it is from there."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    length = float(np.linalg.norm(target - eye)) - stop_short
    if length <= 0:
        return 0
    t = np.arange(0.0, length, step) / np.linalg.norm(target - eye)
    pts = eye + (target - eye) * t[:, None]
    return int(omap.hits(pts, inflated=False).sum())
