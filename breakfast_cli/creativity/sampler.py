"""The Gaussian over object LVs and its thresholded samples (pseudo-LVs).

The paper fits the mean mu and covariance Sigma of the n stored object LVs
and samples N(mu, Sigma).  With n stored LVs in d dimensions Sigma has rank at
most n - 1 < d, so it is singular: it has no Cholesky factor, and the samples
live in the (n-1)-dimensional affine span of the stored LVs.  We handle it
explicitly with one hyperparameter, the **jitter** ``j``:

    Sigma_j = Sigma + j * I          (Sigma: sample covariance, ddof = 1)

``j > 0`` makes Sigma_j positive definite (Cholesky factor) and lets every
dimension move a little, including objects never seen in memory (mean 0,
variance j: such an object appears with probability P(Z > 0.5 / sqrt(j))).
``j = 0`` is allowed and samples the degenerate Gaussian exactly through a
symmetric square root (eigendecomposition, negative round-off clipped).

The default, ``DEFAULT_JITTER``, is not fitted to the paper's table.  It is
the value on the grid {0, 1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3} that
maximises the mean leave-one-out recall over the three presets (hold one taught
breakfast out, draw 50 repaired surprises from the rest, is it re-created?),
seeds 0..19; see docs/creativity.md for the sweep and the exact command.

A pseudo-LV is thresholded at 0.5: an object is in the set when its value is
above 0.5.  Everything is drawn as one (N, d) batch: one normal draw, one
matrix product, one comparison.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.errors import BreakfastError

# Chosen by leave-one-out recall (docs/creativity.md, "Choosing the jitter").
DEFAULT_JITTER = 0.01
THRESHOLD = 0.5


def check_jitter(jitter) -> float:
    try:
        j = float(jitter)
    except (TypeError, ValueError):
        raise BreakfastError(f"--jitter must be a number (got {jitter!r})") from None
    if not math.isfinite(j) or j < 0:
        raise BreakfastError(f"--jitter must be a finite number >= 0 (got {jitter})")
    return j


class GaussianSampler:
    """N(mu, Sigma + jitter * I) fitted to (n, d) object LVs."""

    def __init__(self, lvs: np.ndarray, jitter: float = DEFAULT_JITTER):
        lvs = np.asarray(lvs, dtype=np.float64)
        if lvs.ndim != 2 or len(lvs) == 0:
            raise BreakfastError("the sampler needs at least one stored breakfast")
        self.jitter = check_jitter(jitter)
        self.mean = lvs.mean(axis=0)
        d = lvs.shape[1]
        self.cov = np.cov(lvs, rowvar=False, ddof=1).reshape(d, d) if len(lvs) > 1 else np.zeros((d, d))
        cov = self.cov + self.jitter * np.eye(d)
        if self.jitter > 0:
            self.factor = np.linalg.cholesky(cov)
        else:
            w, v = np.linalg.eigh(cov)
            self.factor = v * np.sqrt(np.clip(w, 0.0, None))
        self._factor_t = np.ascontiguousarray(self.factor.T)

    @property
    def dim(self) -> int:
        return len(self.mean)

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """(n, d) pseudo-LVs (real-valued)."""
        z = rng.standard_normal((n, self.dim))
        return z @ self._factor_t + self.mean

    def sample_sets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """(n, d) bool: thresholded pseudo-LVs."""
        return self.sample(n, rng) > THRESHOLD


def row_keys(s: np.ndarray) -> np.ndarray:
    """One hashable, comparable key per boolean row (uint64 when d <= 64, else bytes)."""
    s = np.asarray(s, dtype=bool)
    packed = np.packbits(s, axis=1, bitorder="little")
    if s.shape[1] <= 64:
        out = np.zeros((len(s), 8), dtype=np.uint8)
        out[:, : packed.shape[1]] = packed
        return out.view("<u8").ravel()
    return np.array([r.tobytes() for r in packed], dtype=object)
