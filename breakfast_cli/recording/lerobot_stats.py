"""Episode statistics as LeRobot keeps them (lerobot/datasets/compute_stats.py): per dimension
min, max, mean, std, count and the quantiles q01..q99; images per channel, shaped (C, 1, 1),
colour in [0, 1] (divided by 255), depth in its stored unit (mm)."""

from __future__ import annotations

import math

import numpy as np

QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)  # lerobot/datasets/compute_stats.py DEFAULT_QUANTILES
QUANTILE_KEYS = tuple(f"q{int(q * 100):02d}" for q in QUANTILES)


class ImageStats:
    """Per-channel min, max, mean, std and quantiles over every pixel of every frame (histograms:
    exact for 8-bit colour, 1 mm bins for depth), shaped as LeRobot keeps image stats: (C, 1, 1)."""

    def __init__(self, channels: int, bins: int, scale: float):
        self.hist = np.zeros((channels, bins), dtype=np.int64)
        self.sum = np.zeros(channels)
        self.sq = np.zeros(channels)
        self.scale = scale  # stored units per bin value: 1/255 for colour (LeRobot's [0, 1]), 1 for mm

    def add(self, image: np.ndarray) -> None:
        img = image.reshape(image.shape[0], image.shape[1], -1)
        for c in range(img.shape[2]):
            v = img[:, :, c].ravel().astype(np.int64)
            self.hist[c] += np.bincount(np.clip(v, 0, self.hist.shape[1] - 1), minlength=self.hist.shape[1])
            vf = v.astype(np.float64)
            self.sum[c] += vf.sum()
            self.sq[c] += (vf * vf).sum()

    def stats(self) -> dict:
        n = self.hist.sum(axis=1)
        out = {"min": [], "max": [], "mean": [], "std": []} | {q: [] for q in QUANTILE_KEYS}
        for c in range(self.hist.shape[0]):
            nz = np.nonzero(self.hist[c])[0]
            mean = self.sum[c] / n[c]
            out["min"].append(nz[0] * self.scale)
            out["max"].append(nz[-1] * self.scale)
            out["mean"].append(mean * self.scale)
            out["std"].append(math.sqrt(max(self.sq[c] / n[c] - mean * mean, 0.0)) * self.scale)
            cum = np.cumsum(self.hist[c])
            for q, key in zip(QUANTILES, QUANTILE_KEYS):
                out[key].append(int(np.searchsorted(cum, q * n[c])) * self.scale)
        doc = {k: [[[float(v)]] for v in vals] for k, vals in out.items()}
        doc["count"] = [int(n[0])]
        return doc


def vector_stats(values: np.ndarray) -> dict:
    """LeRobot's per-dimension stats of a (N, D) array (compute_stats.py get_feature_stats)."""
    v = np.asarray(values, dtype=np.float64)
    doc = {"min": v.min(axis=0), "max": v.max(axis=0), "mean": v.mean(axis=0), "std": v.std(axis=0)}
    doc |= {k: np.quantile(v, q, axis=0) for q, k in zip(QUANTILES, QUANTILE_KEYS)}
    out = {k: [float(x) for x in np.atleast_1d(a)] for k, a in doc.items()}
    out["count"] = [int(v.shape[0])]
    return out
