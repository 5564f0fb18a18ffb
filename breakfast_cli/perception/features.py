"""Colour and shape features of one segment, and its lifted 3D position.

Shape comes from the segment's own 3D points (height above the table, footprint extents
along its principal axes, the height profile that tells a box from a sphere from an open
container); colour from its pixels (chromaticity, Lab, a saturation-weighted hue histogram),
so a change of light intensity moves few of them.
"""

from __future__ import annotations

import numpy as np

HUE_BINS = 12
N_FEATURES = 23 + HUE_BINS


def top_height(seg) -> float:
    return float(np.percentile(seg.heights, 97))


def features(seg, rgb: np.ndarray, intr, depth_med: float) -> np.ndarray:
    import cv2

    h = seg.heights
    top = max(top_height(seg), 1e-3)
    rel = np.clip(h / top, 0, 1.5)
    q = np.percentile(rel, [10, 25, 50, 75])
    frac_top = float(np.mean(h > top - 0.01))
    xy = seg.pts[:, :2]
    c = xy - xy.mean(axis=0)
    cov = c.T @ c / max(len(c) - 1, 1)
    evals, evecs = np.linalg.eigh(cov)
    proj = c @ evecs
    lo = np.percentile(proj, 2, axis=0)
    hi = np.percentile(proj, 98, axis=0)
    ext = np.sort(hi - lo)[::-1]  # major, minor
    area = len(h) * (depth_med / intr.fx) ** 2
    pix = rgb[seg.ys, seg.xs].astype(np.float32)
    s = pix.sum(axis=1, keepdims=True) + 1.0
    chrom = (pix / s).mean(axis=0)
    bright = float(pix.mean()) / 255.0
    lab = cv2.cvtColor(pix.reshape(1, -1, 3).astype(np.uint8), cv2.COLOR_RGB2LAB).reshape(-1, 3).astype(np.float32)
    lab_m = lab.mean(axis=0) / 255.0
    lab_s = lab.std(axis=0) / 255.0
    hsv = cv2.cvtColor(pix.reshape(1, -1, 3).astype(np.uint8), cv2.COLOR_RGB2HSV).reshape(-1, 3).astype(np.float32)
    sat = hsv[:, 1] / 255.0
    hue_hist = np.bincount((hsv[:, 0] * HUE_BINS / 180.0).astype(int).clip(0, HUE_BINS - 1), weights=sat,
                           minlength=HUE_BINS)
    hue_hist = hue_hist / max(float(sat.sum()), 1e-6)
    # top-surface colour (the part least mixed with the table's)
    top_sel = h > top * 0.7
    tchrom = (pix[top_sel] / s[top_sel]).mean(axis=0) if top_sel.any() else chrom
    f = np.concatenate([
        [top, ext[0], ext[1], ext[1] / max(ext[0], 1e-3), area, frac_top, float(np.std(rel))],
        q,
        chrom[:2], tchrom[:2], [bright, float(sat.mean()), float(hsv[:, 2].mean() / 255.0)],
        lab_m, lab_s[1:],
        hue_hist,
    ]).astype(np.float32)
    return f


def lift(seg, table_z: float, top: float) -> np.ndarray:
    """World position of the object's bounding-box centre from its top-surface points.

    The xy is the mid-range of those points along their principal axes, not their mean:
    nearer surface covers more pixels, so a pixel mean leans toward the camera.
    """
    h = seg.heights
    sel = h > top - max(0.01, 0.1 * top)
    if np.count_nonzero(sel) < 5:
        sel = h >= np.median(h)
    xy = seg.pts[sel, :2]
    m = xy.mean(axis=0)
    c = xy - m
    _, evecs = np.linalg.eigh(c.T @ c)
    proj = c @ evecs
    mid = (np.percentile(proj, 3, axis=0) + np.percentile(proj, 97, axis=0)) / 2
    centre = m + evecs @ mid
    return np.array([centre[0], centre[1], table_z + top / 2.0])
