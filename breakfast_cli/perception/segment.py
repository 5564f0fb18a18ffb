"""From a depth image and the camera pose: the table plane, and the object segments above it.

Only the depth image, the intrinsics and the camera pose go in (plus the RGB for features,
see features.py).  Steps:
  1. 5x5 median filter of the depth (keeps holes as holes);
  2. RANSAC for the dominant level plane above the floor (the robot knows which way is
     up and where the floor is from its own kinematics; it does not know the table);
  3. the table top = the largest connected patch of plane inliers, its extent the minimum
     rectangle around their world xy;
  4. object pixels = valid pixels 7 mm .. 0.5 m above the plane whose world xy falls on the
     table top, cut along depth discontinuities;
  5. connected components, small ones (noise) dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_HEIGHT = 0.007  # m above the plane: thinner than a knife is table
MAX_HEIGHT = 0.5
PLANE_TOL = 0.008
MIN_AREA_M2 = 2.5e-4  # fronto-parallel area of a segment (about 1.6 cm square)
MIN_TABLE_Z, MAX_TABLE_Z = 0.25, 1.6
BORDER = 2  # px: a segment this close to the image edge is cut by it


@dataclass
class Segment:
    ys: np.ndarray  # pixel rows
    xs: np.ndarray  # pixel columns
    pts: np.ndarray  # N x 3 world points
    heights: np.ndarray  # N, above the plane
    box: tuple[int, int, int, int]  # x, y, w, h
    truncated: bool = False  # touches the image border: part of the object may be outside


@dataclass
class SceneCut:
    plane: tuple[np.ndarray, float] | None  # world normal n (n_z > 0), offset d: n.p + d = 0
    table_z: float
    segments: list[Segment]
    depth: np.ndarray  # the filtered depth


class _Rays:
    """Per-pixel camera rays for one intrinsics (cached)."""

    _cache: dict = {}

    @classmethod
    def get(cls, intr):
        key = (intr.width, intr.height, intr.fx, intr.fy)
        if key not in cls._cache:
            u = (np.arange(intr.width, dtype=np.float32) - intr.cx) / intr.fx
            v = (np.arange(intr.height, dtype=np.float32) - intr.cy) / intr.fy
            cls._cache[key] = (u[None, :], v[:, None])
        return cls._cache[key]


def backproject(depth, intr, pose, ys, xs) -> np.ndarray:
    z = depth[ys, xs].astype(np.float64)
    x = (xs - intr.cx) / intr.fx * z
    y = (ys - intr.cy) / intr.fy * z
    return pose.to_world(np.stack([x, y, z], axis=1))


def fit_plane(pts: np.ndarray, rng: np.random.Generator, iters: int = 60):
    """RANSAC for a level plane z = c (tables are level; gravity is known to the robot).

    Returns (n, d, inlier mask) with n = (0, 0, 1), or None.
    """
    if len(pts) < 50:
        return None
    z = pts[:, 2]
    cands = z[rng.integers(0, len(z), size=iters)]
    counts = [(np.count_nonzero(np.abs(z - c) < PLANE_TOL), c) for c in cands]
    _, best = max(counts)
    inl = np.abs(z - best) < PLANE_TOL
    c = float(np.median(z[inl]))
    inl = np.abs(z - c) < PLANE_TOL
    c = float(np.mean(z[inl]))
    return np.array([0.0, 0.0, 1.0]), -c, np.abs(z - c) < PLANE_TOL


def cut_scene(depth: np.ndarray, intr, pose, seed: int = 0) -> SceneCut:
    import cv2

    depth = np.ascontiguousarray(depth, dtype=np.float32)
    filt = cv2.medianBlur(depth, 5)
    filt[depth <= 0] = 0.0
    valid = filt > 0
    h, w = filt.shape
    ru, rv = _Rays.get(intr)
    # world z of every pixel (cheap: only the third row of R is needed)
    r3 = pose.R[2]
    wz = filt * (r3[0] * ru + r3[1] * rv + r3[2]) + pose.t[2]
    # plane candidates: a subsample of valid pixels within table heights
    step = 4
    sub = valid[::step, ::step] & (wz[::step, ::step] > MIN_TABLE_Z) & (wz[::step, ::step] < MAX_TABLE_Z)
    ys, xs = np.nonzero(sub)
    ys, xs = ys * step, xs * step
    rng = np.random.default_rng(seed)
    pts = backproject(filt, intr, pose, ys, xs)
    fit = fit_plane(pts, rng)
    if fit is None:
        return SceneCut(None, 0.0, [], filt)
    n, d, _ = fit
    # height above the plane for every pixel: n.(R p_cam + t) + d
    nc = pose.R.T @ n
    height = filt * (nc[0] * ru + nc[1] * rv + nc[2]) + (n @ pose.t + d)
    height[~valid] = np.nan
    inlier = valid & (np.abs(height) < 0.012)
    # the table top: the largest connected patch of inliers (on a coarse grid: fast)
    small = cv2.resize(inlier.astype(np.uint8), (w // 4, h // 4), interpolation=cv2.INTER_NEAREST)
    count, lab, stats, _ = cv2.connectedComponentsWithStats(small, connectivity=8)
    if count < 2:
        return SceneCut((n, d), float(-d / n[2]), [], filt)
    biggest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    ty, tx = np.nonzero(lab == biggest)
    tpts = backproject(filt, intr, pose, ty * 4, tx * 4)
    rect = cv2.minAreaRect(tpts[:, :2].astype(np.float32))
    (rcx, rcy), (rw, rh), ang = rect
    a = np.deg2rad(ang)
    ca, sa = np.cos(a), np.sin(a)
    # object pixels
    cand = valid & (height > MIN_HEIGHT) & (height < MAX_HEIGHT)
    cy_, cx_ = np.nonzero(cand)
    if len(cy_) == 0:
        return SceneCut((n, d), float(-d / n[2]), [], filt)
    cpts = backproject(filt, intr, pose, cy_, cx_)
    dx, dy = cpts[:, 0] - rcx, cpts[:, 1] - rcy
    lx, ly = ca * dx + sa * dy, -sa * dx + ca * dy
    on_top = (np.abs(lx) <= rw / 2 + 0.01) & (np.abs(ly) <= rh / 2 + 0.01)
    mask = np.zeros((h, w), np.uint8)
    mask[cy_[on_top], cx_[on_top]] = 1
    # cut along depth discontinuities
    thr = 0.02 + 0.02 * filt
    jump = np.zeros((h, w), bool)
    dzx = np.abs(np.diff(filt, axis=1)) > thr[:, 1:]
    dzy = np.abs(np.diff(filt, axis=0)) > thr[1:, :]
    jump[:, 1:] |= dzx
    jump[:, :-1] |= dzx
    jump[1:, :] |= dzy
    jump[:-1, :] |= dzy
    mask[jump] = 0
    count, lab, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    # world points of all object pixels, indexed through a lookup image
    segments = []
    order = np.argsort(lab[cy_, cx_], kind="stable")
    labels_sorted = lab[cy_, cx_][order]
    bounds = np.searchsorted(labels_sorted, np.arange(count + 1))
    for k in range(1, count):
        area = stats[k, cv2.CC_STAT_AREA]
        if area < 12:
            continue
        idx = order[bounds[k]:bounds[k + 1]]
        if len(idx) == 0:
            continue
        zmed = float(np.median(filt[cy_[idx], cx_[idx]]))
        if len(idx) * (zmed / intr.fx) ** 2 < MIN_AREA_M2:
            continue
        box = (int(stats[k, 0]), int(stats[k, 1]), int(stats[k, 2]), int(stats[k, 3]))
        truncated = box[0] <= BORDER or box[1] <= BORDER or box[0] + box[2] >= w - BORDER or \
            box[1] + box[3] >= h - BORDER
        segments.append(Segment(cy_[idx], cx_[idx], cpts[idx], height[cy_[idx], cx_[idx]], box, truncated))
    return SceneCut((n, d), float(-d / n[2]), segments, filt)


SPLIT_ITERS = 10  # 2-means iterations when a piece is split in two


def split_in_two(seg: Segment) -> list[Segment] | None:
    """A piece as two halves about the principal axis of its points in the table's plane
    (2-means, started at its two ends), for two things standing close enough that their depth
    joins them (a carton beside a look-alike a finger's width away); None when it does not
    split (too few points, or one side empty)."""
    if len(seg.pts) < 20:
        return None
    xy = seg.pts[:, :2]
    c = xy - xy.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    u = c @ vt[0]
    centres = np.array([np.percentile(u, 10), np.percentile(u, 90)])
    side = u > centres.mean()
    for _ in range(SPLIT_ITERS):
        if side.all() or not side.any():
            return None
        centres = np.array([u[~side].mean(), u[side].mean()])
        new = np.abs(u - centres[1]) < np.abs(u - centres[0])
        if np.array_equal(new, side):
            break
        side = new
    parts = []
    for keep in (~side, side):
        ys, xs = seg.ys[keep], seg.xs[keep]
        if len(ys) < 10:
            return None
        box = (int(xs.min()), int(ys.min()), int(xs.max() - xs.min() + 1), int(ys.max() - ys.min() + 1))
        parts.append(Segment(ys, xs, seg.pts[keep], seg.heights[keep], box, seg.truncated))
    return parts
