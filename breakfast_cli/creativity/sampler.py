"""The Gaussian over object LVs and its thresholded samples (pseudo-LVs).

The paper fits the mean mu and covariance Sigma of the n stored object LVs
and samples N(mu, Sigma).  With n stored LVs in d dimensions Sigma has rank at
most n - 1 < d: it is singular, has no Cholesky factor, and its samples live
in the (n-1)-dimensional affine span of the stored LVs.  Two decisions:

* Without jitter we never factor Sigma.  With the centred data C (n x d) and
  Sigma = C^T C / (n - 1) (sample covariance, ddof = 1),
  ``mu + C^T z / sqrt(n - 1)`` with z ~ N(0, I_n) is exactly N(mu, Sigma),
  singular or not, and costs n normals a row.
* The documented hyperparameter is the **jitter** j added to the diagonal of
  the objects the user has shown, and only those: N(mu, Sigma + j D), D the
  0/1 diagonal of the objects present in some stored LV (the memory's
  *support*).  On the support the matrix is positive definite and we draw
  through the Cholesky factor of that block (one normal per support object
  a row); off it mean and variance are both 0, so an object never taught is
  never sampled.  Why: the jitter is there to let samples leave the span of
  memory among the user's own objects, not to invent preferences with no
  evidence; spread on every dimension put 5-sigma tails of juice, tea or a
  fork the user never showed into surprises, which repair then called valid
  because a food nobody taught has no rule (docs/creativity.md, "Surprises
  stay personal").
  Both factors are unique (no eigenvector sign or basis choice), so a seed
  gives the same samples whatever the LAPACK.

``DEFAULT_JITTER`` is not fitted to the paper's table.  It is chosen by
leave-one-out recall (hold one taught breakfast out, draw 50 samples from the
rest through the whole pipeline, is it re-created?) over the three presets,
seeds 0..99, on the grid {0, 1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3},
taking the largest jitter within one standard error of the best (the
one-standard-error rule).  docs/creativity.md has the sweep, the figure and the
command that made them.

A pseudo-LV is thresholded at 0.5: an object is in the set when its value is
above 0.5.  Everything is drawn as one (N, .) batch: normal draws, one matrix
product, one comparison; no Python loop over samples or dimensions.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_JITTER

# Chosen by leave-one-out recall (docs/creativity.md, "Choosing the jitter").
DEFAULT_JITTER = 0.01
THRESHOLD = 0.5


def check_jitter(jitter) -> float:
    try:
        j = float(jitter)
    except (TypeError, ValueError):
        raise BreakfastError(f"--jitter must be a number (got {jitter!r})") from None
    if not math.isfinite(j) or not 0 <= j <= MAX_JITTER:
        raise BreakfastError(f"--jitter must be a finite number from 0 to {MAX_JITTER:g} (got {jitter})")
    return j


class GaussianSampler:
    """N(mu, Sigma + jitter * D) fitted to (n, d) object LVs; D: 1 on the memory's objects, 0 elsewhere."""

    def __init__(self, lvs: np.ndarray, jitter: float = DEFAULT_JITTER):
        lvs = np.asarray(lvs, dtype=np.float64)
        if lvs.ndim != 2 or len(lvs) == 0:
            raise BreakfastError("the sampler needs at least one stored breakfast")
        self.jitter = check_jitter(jitter)
        self.mean = lvs.mean(axis=0)
        n, d = lvs.shape
        # data factor: data^T data = Sigma (ddof = 1); zero for a single LV
        data = (lvs - self.mean) / math.sqrt(n - 1) if n > 1 else np.zeros_like(lvs)
        self._sigma = data.T @ data
        self.support = (lvs > 0.5).any(axis=0)  # objects in some stored breakfast
        if self.jitter > 0:
            # factor^T factor = cov, nonzero only on the support's columns (off it the variance is 0);
            # C-contiguous (a transposed view makes the matmul ~5x slower)
            on = np.flatnonzero(self.support)
            block = self._sigma[np.ix_(on, on)] + self.jitter * np.eye(len(on))
            self.factor = np.zeros((len(on), d))
            self.factor[:, on] = np.linalg.cholesky(block).T
            self.factor = np.ascontiguousarray(self.factor)
        else:
            self.factor = np.ascontiguousarray(data)

    @property
    def dim(self) -> int:
        return len(self.mean)

    @property
    def cov(self) -> np.ndarray:
        """Sigma + jitter * D (D: the diagonal of the memory's objects)."""
        return self._sigma + self.jitter * np.diag(self.support.astype(float))

    def sample(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """(n, d) pseudo-LVs (real-valued)."""
        x = rng.standard_normal((n, len(self.factor))) @ self.factor
        x += self.mean
        return x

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
