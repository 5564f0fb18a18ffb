"""The robot's own map of its home: scan-matching SLAM on a record of its laser and odometry.

    result = build_map(odometry, scans, FETCH_LASER)   # odometry: [(x, y, yaw)] in the odometry
                                                       # frame, one per scan; scans: [ranges]
    result.image, result.origin, result.resolution      # a map_server map (0 occ, 254 free, 205 unknown)
    result.poses                                        # the keyframes' optimised poses (map frame)
    result.stats                                        # keyframes, matches, loop closures, ...

Robot side: this sees what a Fetch records while its owner drives it round the house (/odom
and /base_scan) and nothing else, as slam_karto (what Fetch's fetch_navigation build_map.launch
runs) does.  The map frame is where the record starts: the first keyframe is (0, 0, 0).

The parts, each a well-kept library's job:

- keyframes: a scan is kept once the odometry has moved KEY_DISTANCE or turned KEY_HEADING
  since the last kept one (Karto's minimum_travel_distance / heading, of the same order);
- scan matching: each keyframe's points against the previous keyframe's, from the odometry's
  guess, by small_gicp's point-to-plane ICP (Koide's small_gicp; the planar scan is stood up as
  a short wall of three layers so that a wall's normal is horizontal).  The match's Hessian, with
  the laser's statistical range error (its datasheet's 20 mm), is the edge's information; a
  failed match falls back to an odometry edge with Fetch's amcl odometry noise;
- loop closures: each keyframe is also matched to the nearest keyframe at least LOOP_GAP
  keyframes older within LOOP_RADIUS that faced the same way to within LOOP_MAX_TURN (as the
  current graph believes), accepted when most of its
  points find a partner; such an edge carries a Cauchy robust kernel, so one wrong closure is
  outvoted rather than obeyed;
- the pose graph: gtsam's iSAM2 over Pose2 with a prior on the first keyframe, updated at each
  keyframe (Kaess et al. 2012), then relinearised to convergence at the end;
- the grid: every keyframe's beams traced from its optimised pose into hit and pass counts on a
  5 cm grid; a cell hit in more than OCC_THRESH of the scans that reached it is occupied
  (gmapping's occ_thresh, 0.25), one only passed through is free, one never reached unknown.

gtsam and small_gicp are the `mapping` extra (pip install 'breakfast-cli[mapping]').
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.body.sensors import LaserSpec, beam_angles

RESOLUTION = 0.05  # m: Fetch's navigation maps (and the site's) are 5 cm
KEY_DISTANCE, KEY_HEADING = 0.2, math.radians(10.0)
LOOP_GAP, LOOP_RADIUS = 10, 1.5  # keyframes, m
# an old keyframe faced within this of the new one: their 220-degree scans share most of the room
LOOP_MAX_TURN = math.radians(90.0)
LOOP_KERNEL = 3.0  # whitened error (sigmas) past which a closure's pull is doubted (Cauchy)
LOOP_MIN_INLIERS = 0.6  # share of a keyframe's points that must find a partner for a closure
MATCH_MAX_DIST = 0.3  # m, ICP correspondence gate
MATCH_MAX_JUMP = (0.3, math.radians(10.0))  # a match this far from its guess is not believed
LAYERS = (-0.02, 0.0, 0.02)  # m: the planar scan stood up as a wall for point-to-plane ICP
MIN_POINTS = 50  # returns (thinned) a scan needs to be matched at all
DOWNSAMPLE = 0.03  # m, voxel size of the matched clouds
OCC_THRESH = 0.25  # gmapping's occ_thresh
MARGIN = 0.5  # m of unknown about what was seen
ODOM_SIGMA = (0.05, 0.05, math.radians(3.0))  # per keyframe edge when a match fails (see _odom_noise)
PRIOR_SIGMA = (1e-3, 1e-3, 1e-4)
UNKNOWN, FREE, OCCUPIED = 205, 254, 0


def point_sigma(spec: LaserSpec) -> float:
    """One return's whole error as the datasheet bounds it: the statistical sigma and the
    systematic bound taken as a rectangular spread (sigma = bound / sqrt 3, the GUM's 4.3.7).
    The systematic part is common to a scan's beams, so it does not average away over a
    match's hundreds of points as independent noise would; counting it per point keeps the
    match's information from claiming a precision its scans do not have."""
    return math.sqrt(spec.range_sigma ** 2 + (spec.range_systematic / math.sqrt(3.0)) ** 2)


def _libraries():
    try:
        import gtsam
        import small_gicp
    except ImportError:
        raise BreakfastError("the mapping run needs gtsam and small_gicp: pip install 'breakfast-cli[mapping]'") from None
    return gtsam, small_gicp


@dataclass
class SlamResult:
    image: np.ndarray  # uint8 [rows, cols], row 0 at the top (the PGM's order)
    origin: tuple[float, float, float]
    resolution: float
    poses: list = field(default_factory=list)  # keyframes' optimised poses (x, y, yaw)
    keyframes: list = field(default_factory=list)  # their indices in the record
    stats: dict = field(default_factory=dict)


def _points(ranges, spec: LaserSpec, angles) -> np.ndarray:
    """A scan's returns as xy in the base frame."""
    r = np.asarray(ranges, float)
    ok = np.isfinite(r) & (r >= spec.min_range) & (r < spec.max_range)
    return np.stack([spec.mount_x + r[ok] * np.cos(angles[ok]), r[ok] * np.sin(angles[ok])], axis=1)


def _stood_up(xy: np.ndarray) -> np.ndarray:
    return np.concatenate([np.column_stack([xy, np.full(len(xy), z)]) for z in LAYERS])


def _matrix(pose) -> np.ndarray:
    x, y, t = pose
    c, s = math.cos(t), math.sin(t)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:2, 3] = (x, y)
    return m


def _planar(m: np.ndarray) -> tuple[float, float, float]:
    return (float(m[0, 3]), float(m[1, 3]), math.atan2(float(m[1, 0]), float(m[0, 0])))


def _between(a, b):
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, (b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi)


class _Matcher:
    """small_gicp's point-to-plane ICP between two keyframes' clouds (each prepared once)."""

    def __init__(self, small_gicp, sigma: float):
        self.sg, self.sigma = small_gicp, sigma
        self.clouds: list = []

    def add(self, xy: np.ndarray) -> None:
        # thinned in the plane first, then stood up: the layers lie closer than the thinned
        # points, so a point's neighbours span its wall's height and its normal lies flat
        flat = self.sg.voxelgrid_sampling(np.column_stack([xy, np.zeros(len(xy))]), DOWNSAMPLE)
        cloud = self.sg.PointCloud(_stood_up(np.asarray(flat.points())[:, :2]))
        tree = self.sg.KdTree(cloud)
        self.sg.estimate_normals(cloud, tree, num_neighbors=10)
        self.clouds.append((cloud, tree))

    def match(self, target: int, source: int, guess):
        """(relative pose of `source` in `target`'s frame, its 3x3 information, inlier share) or None."""
        tc, tt = self.clouds[target]
        sc, _ = self.clouds[source]
        if min(tc.size(), sc.size()) < MIN_POINTS * len(LAYERS):
            return None
        res = self.sg.align(tc, sc, tt, init_T_target_source=_matrix(guess), registration_type="PLANE_ICP",
                            max_correspondence_distance=MATCH_MAX_DIST, max_iterations=30)
        if not res.converged:
            return None
        rel = _planar(res.T_target_source)
        jump = _between(guess, rel)
        if math.hypot(jump[0], jump[1]) > MATCH_MAX_JUMP[0] or abs(jump[2]) > MATCH_MAX_JUMP[1]:
            return None
        inliers = res.num_inliers / max(1, sc.size())
        # small_gicp's tangent is (rx, ry, rz, tx, ty, tz); Pose2's is (x, y, theta).  The three
        # layers repeat every point, so the Hessian counts each return three times.
        h = np.asarray(res.H)[np.ix_([3, 4, 2], [3, 4, 2])] / (len(LAYERS) * self.sigma ** 2)
        if np.linalg.eigvalsh(h).min() <= 0.0:  # a corridor-like scan: a direction it cannot tell
            return None
        return rel, h, inliers


def build_map(odometry, scans, spec: LaserSpec, resolution: float = RESOLUTION) -> SlamResult:
    """The map a scan-matching SLAM makes of one record (see the module's note)."""
    gtsam, small_gicp = _libraries()
    if len(odometry) != len(scans) or not len(scans):
        raise BreakfastError("a mapping record needs one odometry reading per scan, and at least one scan")
    angles = beam_angles(spec)
    keys = [0]
    for k in range(1, len(scans)):
        d = _between(odometry[keys[-1]], odometry[k])
        if math.hypot(d[0], d[1]) >= KEY_DISTANCE or abs(d[2]) >= KEY_HEADING:
            keys.append(k)
    if keys[-1] != len(scans) - 1:
        keys.append(len(scans) - 1)  # the last scan, where the run ended
    matcher = _Matcher(small_gicp, point_sigma(spec))
    isam = gtsam.ISAM2(gtsam.ISAM2Params())
    graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
    graph.add(gtsam.PriorFactorPose2(0, gtsam.Pose2(0.0, 0.0, 0.0), gtsam.noiseModel.Diagonal.Sigmas(PRIOR_SIGMA)))
    values.insert(0, gtsam.Pose2(0.0, 0.0, 0.0))
    matcher.add(_points(scans[0], spec, angles))
    estimate = [(0.0, 0.0, 0.0)]
    stats = {"scans": len(scans), "keyframes": len(keys), "matched": 0, "odometry_edges": 0,
             "loop_closures": 0, "loop_candidates": 0}
    odom_noise = gtsam.noiseModel.Diagonal.Sigmas(ODOM_SIGMA)
    robust = gtsam.noiseModel.mEstimator.Cauchy(LOOP_KERNEL)
    for n in range(1, len(keys)):
        guess = _between(odometry[keys[n - 1]], odometry[keys[n]])
        matcher.add(_points(scans[keys[n]], spec, angles))
        m = matcher.match(n - 1, n, guess)
        if m is None:
            rel = guess
            graph.add(gtsam.BetweenFactorPose2(n - 1, n, gtsam.Pose2(*rel), odom_noise))
            stats["odometry_edges"] += 1
        else:
            rel, info, _ = m
            graph.add(gtsam.BetweenFactorPose2(n - 1, n, gtsam.Pose2(*rel), gtsam.noiseModel.Gaussian.Information(info)))
            stats["matched"] += 1
        prev = estimate[n - 1]
        c, s = math.cos(prev[2]), math.sin(prev[2])
        here = (prev[0] + c * rel[0] - s * rel[1], prev[1] + s * rel[0] + c * rel[1], prev[2] + rel[2])
        values.insert(n, gtsam.Pose2(*here))
        # a loop: the nearest old keyframe, as the graph believes now
        best, best_d = None, LOOP_RADIUS
        for j in range(0, n - LOOP_GAP):
            d = math.hypot(estimate[j][0] - here[0], estimate[j][1] - here[1])
            facing = abs((estimate[j][2] - here[2] + math.pi) % (2 * math.pi) - math.pi) < LOOP_MAX_TURN
            if d < best_d and facing:
                best, best_d = j, d
        if best is not None:
            stats["loop_candidates"] += 1
            lm = matcher.match(best, n, _between(estimate[best], here))
            if lm is not None and lm[2] >= LOOP_MIN_INLIERS:
                noise = gtsam.noiseModel.Robust.Create(robust, gtsam.noiseModel.Gaussian.Information(lm[1]))
                graph.add(gtsam.BetweenFactorPose2(best, n, gtsam.Pose2(*lm[0]), noise))
                stats["loop_closures"] += 1
        isam.update(graph, values)
        graph, values = gtsam.NonlinearFactorGraph(), gtsam.Values()
        result = isam.calculateEstimate()
        estimate = [_pose(result.atPose2(k)) for k in range(n + 1)]
    # the whole graph once more to convergence (batch Levenberg-Marquardt from iSAM2's answer)
    full = isam.getFactorsUnsafe()
    result = gtsam.LevenbergMarquardtOptimizer(full, isam.calculateEstimate()).optimize()
    poses = [_pose(result.atPose2(k)) for k in range(len(keys))]
    image, origin = occupancy_image([scans[k] for k in keys], poses, spec, resolution)
    stats["odometry_drift_m"] = round(math.hypot(*_between(poses[-1], _between(odometry[0], odometry[-1]))[:2]), 4)
    return SlamResult(image, origin, resolution, poses, keys, stats)


def _pose(p) -> tuple[float, float, float]:
    return (float(p.x()), float(p.y()), float(p.theta()))


def occupancy_image(scans, poses, spec: LaserSpec, resolution: float = RESOLUTION):
    """(uint8 map_server image, origin (x, y, 0)): the beams traced from their poses (see the note)."""
    angles = beam_angles(spec)
    rays = []
    for ranges, (x, y, t) in zip(scans, poses):
        r = np.asarray(ranges, float)
        ok = np.isfinite(r) & (r >= spec.min_range) & (r < spec.max_range)
        c, s = math.cos(t), math.sin(t)
        ox, oy = x + c * spec.mount_x, y + s * spec.mount_x
        a = t + angles[ok]
        rays.append((np.full(ok.sum(), ox), np.full(ok.sum(), oy), r[ok], a))
    ox, oy, rr, aa = (np.concatenate(v) for v in zip(*rays))
    ex, ey = ox + rr * np.cos(aa), oy + rr * np.sin(aa)
    lo = np.floor((np.minimum(ex.min(), ox.min()) - MARGIN) / resolution) * resolution
    lo_y = np.floor((np.minimum(ey.min(), oy.min()) - MARGIN) / resolution) * resolution
    hi = np.maximum(ex.max(), ox.max()) + MARGIN
    hi_y = np.maximum(ey.max(), oy.max()) + MARGIN
    nx, ny = int(math.ceil((hi - lo) / resolution)), int(math.ceil((hi_y - lo_y) / resolution))
    hits = np.zeros(nx * ny, np.int64)
    passes = np.zeros(nx * ny, np.int64)
    ei = np.floor((ex - lo) / resolution).astype(np.int64)
    ej = np.floor((ey - lo_y) / resolution).astype(np.int64)
    np.add.at(hits, ei * ny + ej, 1)
    # the cells each beam passed through before its end: samples every half cell, each cell once a beam
    step = resolution / 2
    for k in range(0, len(rr), 4096):
        sl = slice(k, k + 4096)
        n = int(np.ceil(rr[sl].max() / step))
        d = np.arange(n) * step
        keep = d[None, :] < (rr[sl, None] - resolution / 2)
        px = ox[sl, None] + np.cos(aa[sl])[:, None] * d[None, :]
        py = oy[sl, None] + np.sin(aa[sl])[:, None] * d[None, :]
        cell = np.floor((px - lo) / resolution).astype(np.int64) * ny + np.floor((py - lo_y) / resolution).astype(np.int64)
        end = ei[sl] * ny + ej[sl]
        keep &= cell != end[:, None]  # the beam's own end cell counts as its hit, not a pass
        # one count per beam and cell: unique per row
        ids = (np.arange(cell.shape[0])[:, None] * (nx * ny) + cell)[keep]
        passes += np.bincount(np.unique(ids) % (nx * ny), minlength=nx * ny)
    visits = hits + passes
    grid = np.full(nx * ny, UNKNOWN, np.uint8)
    seen = visits > 0
    grid[seen] = np.where(hits[seen] > OCC_THRESH * visits[seen], OCCUPIED, FREE)
    grid = grid.reshape(nx, ny)  # [i along x, j along y]
    return np.ascontiguousarray(np.flipud(grid.T)), (round(float(lo), 6), round(float(lo_y), 6), 0.0)
