"""The STM window k against simulated users (beyond the paper: "more experiments ... to
analyze the effect of this hyperparameter on the choice of breakfast options").

For each user model and each k, the same people (one per seed) live ``days`` days
with the robot.  A share of the days (the paper: every 5th) is robot-chosen: no
name is given and the robot serves argmin M, M = times eaten in the last k days
per taught option, a tie broken at random (the robot's own seeded stream), as
memory/stm.py does.  On the other days the user asks for what they want (see
experiments/users.py).  Per run we measure:

* ``variety_entropy``: the entropy (bits) of what was eaten over the run;
* ``distinct_per_30_days``: distinct options eaten in a 30-day window, averaged
  over every 30-day window of the run (the whole run when it is shorter);
* ``repeat_gap_days``: the mean number of days between two breakfasts of the
  same option (null when no option was eaten twice);
* ``satisfied``: the share of robot-chosen days the user was satisfied with;
* ``ties``: the share of robot-chosen days on which more than one option was
  least eaten, so that the tie-break, not the counts, decided.

Every k and seed runs at once as numpy arrays of shape (k, seed, option): one
Python loop over the days, with the STM window kept as running counts (a ring
of past choices subtracts the day that leaves the window).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_DAYS
from breakfast_cli.experiments.users import MODELS, SATISFIED_TOL, Population, UserModel

DISTINCT_WINDOW = 30
PAPER_K = 5
METRICS = ("variety_entropy", "distinct_per_30_days", "repeat_gap_days", "satisfied", "ties")


def parse_k_range(text: str) -> list[int]:
    """'1..14' -> [1, ..., 14]; '5' -> [5]; '1,3,7' -> [1, 3, 7]; every k >= 1."""
    text = str(text).strip()
    try:
        if ".." in text:
            lo, hi = (int(p) for p in text.split("..", 1))
            if hi < lo:
                raise BreakfastError(f"--k {text}: the range runs backwards (write {hi}..{lo})")
            if hi > MAX_DAYS:  # checked before the list is built
                raise BreakfastError(f"--k {text}: the STM window must be at most {MAX_DAYS} days (got {hi})")
            ks = list(range(lo, hi + 1))
        else:
            ks = [int(p) for p in text.split(",")]
    except ValueError:
        raise BreakfastError(f"--k must look like A..B, N or A,B,C (got '{text}')") from None
    bad = [k for k in ks if k < 1]
    if bad:
        raise BreakfastError(f"--k {text}: the STM window must be at least 1 day (got {bad[0]})")
    if max(ks) > MAX_DAYS:
        raise BreakfastError(f"--k {text}: the STM window must be at most {MAX_DAYS} days (got {max(ks)})")
    if len(set(ks)) != len(ks):
        raise BreakfastError(f"--k {text}: a window is given twice")
    return ks


def check_share(share) -> Fraction:
    """The share of robot-chosen days, 0 < share <= 1, as an exact fraction (0.2: every 5th day)."""
    try:
        f = Fraction(str(share)).limit_denominator(10_000)
    except (ValueError, ZeroDivisionError):
        raise BreakfastError(f"--robot-share must be a number in (0, 1] (got {share})") from None
    if not 0 < f <= 1:
        raise BreakfastError(f"--robot-share must be in (0, 1] (got {share}): 0.2 is the paper's every 5th day")
    return f


def robot_days(days: int, share: Fraction) -> np.ndarray:
    """Which of days 1..days are robot-chosen: day d iff floor(d * share) steps up on d,
    so share 1/5 gives days 5, 10, 15, ... as in the paper."""
    d = np.arange(1, days + 1)
    return (d * share.numerator) // share.denominator > ((d - 1) * share.numerator) // share.denominator


def check_days(days: int, share: Fraction) -> None:
    if isinstance(days, bool) or not isinstance(days, int) or days < 1:
        raise BreakfastError(f"--days must be at least 1 (got {days})")
    if not robot_days(days, share).any():
        first = int(np.ceil(share.denominator / share.numerator))
        raise BreakfastError(
            f"--days {days} has no robot-chosen day at --robot-share {float(share):g} (the first is day {first})"
        )


MAX_CELLS = 5_000_000  # numbers per state array held at once (a few hundred MB at most)


def check_size(ks, seeds, n_options: int) -> None:
    """Every k and seed runs at once: refuse a sweep whose arrays would not fit in memory."""
    cells = len(ks) * len(seeds) * max(n_options, max(ks) + 1, DISTINCT_WINDOW + 1)
    if cells > MAX_CELLS:
        raise BreakfastError(
            f"the sweep would hold {cells:,} numbers per array at once (limit {MAX_CELLS:,}): "
            "use fewer seeds or a shorter --k range, or run it in parts"
        )


def check_seeds(seeds: list[int]) -> list[int]:
    if any(s < 0 for s in seeds):
        raise BreakfastError(f"seeds must be >= 0 (got {min(seeds)})")
    return seeds


@dataclass
class RunMetrics:
    """Per (k, seed) arrays of one user model's runs."""

    variety_entropy: np.ndarray
    distinct_per_30_days: np.ndarray
    repeat_gap_days: np.ndarray  # nan where no option was eaten twice
    satisfied: np.ndarray
    ties: np.ndarray
    eaten: np.ndarray | None = None  # (k, seed, day) option eaten, with record=True (to check against memory/stm.py)


def simulate(model: str | UserModel, n_options: int, ks, seeds, days: int, share: Fraction, record: bool = False) -> RunMetrics:
    """Every k x seed run of one user model (by name, or a UserModel of your own), as arrays of
    shape (len(ks), len(seeds))."""
    pop = Population(MODELS[model] if isinstance(model, str) else model, n_options, seeds)
    K, S, n = len(ks), len(seeds), n_options
    k_col = np.asarray(ks)[:, None]  # (K, 1)
    robot = robot_days(days, share)
    ring_len = max(max(ks), DISTINCT_WINDOW) + 1  # past choices still needed: the oldest leaves the window today
    ring = np.zeros((K, S, ring_len), dtype=np.int64)
    stm = np.zeros((K, S, n), dtype=np.int64)  # times eaten in the last k days
    month = np.zeros((K, S, n), dtype=np.int64)  # times eaten in the last 30 days
    totals = np.zeros((K, S, n), dtype=np.int64)
    last_day = np.zeros((K, S, n), dtype=np.int64)  # 0: never eaten
    satiety = np.zeros((K, S, n))
    gap_sum, gap_n = np.zeros((K, S)), np.zeros((K, S))
    satisfied, ties = np.zeros((K, S)), np.zeros((K, S))
    distinct_sum, windows = np.zeros((K, S)), 0
    eye = np.eye(n, dtype=np.int64)
    ki, si = np.indices((K, S))
    tie_rng = [np.random.default_rng(np.random.SeedSequence([int(s), 0x57A])) for s in seeds]  # the robot's tie-break
    retention = pop.model.retention
    eaten = np.zeros((K, S, days), dtype=np.int64) if record else None
    for t in range(1, days + 1):
        pop.start_day()
        worth = pop.worth(satiety)
        if robot[t - 1]:
            least = stm == stm.min(axis=-1, keepdims=True)
            ties += least.sum(axis=-1) > 1
            draw = np.stack([r.random(n) for r in tie_rng])  # (S, n): one draw per seed and day, shared by every k
            choice = np.where(least, draw, -1.0).argmax(axis=-1)
            satisfied += pop.satisfaction(worth, choice) >= -SATISFIED_TOL
        else:
            choice = pop.choose(worth)
        ate = eye[choice]
        if record:
            eaten[:, :, t - 1] = choice
        ring[:, :, t % ring_len] = choice
        stm += ate
        old = np.take_along_axis(ring, np.broadcast_to(((t - k_col) % ring_len)[..., None], (K, S, 1)), axis=-1)[..., 0]
        stm -= eye[old] * (t - k_col >= 1)[..., None]  # the day t - k leaves the window
        month += ate
        if t > DISTINCT_WINDOW:
            month -= eye[ring[:, :, (t - DISTINCT_WINDOW) % ring_len]]
        if t >= DISTINCT_WINDOW:
            distinct_sum += (month > 0).sum(axis=-1)
            windows += 1
        totals += ate
        prev = last_day[ki, si, choice]
        gap_sum += np.where(prev > 0, t - prev, 0)
        gap_n += prev > 0
        last_day[ki, si, choice] = t
        satiety = satiety * retention + ate if pop.model.satiation else satiety
        pop.end_of_day()
    p = totals / days
    with np.errstate(divide="ignore", invalid="ignore"):
        entropy = -(np.where(p > 0, p * np.log2(np.where(p > 0, p, 1.0)), 0.0)).sum(axis=-1)
        gap = np.where(gap_n > 0, gap_sum / np.maximum(gap_n, 1), np.nan)
    distinct = distinct_sum / windows if windows else (totals > 0).sum(axis=-1).astype(float)  # a run under 30 days: the whole run
    n_robot = robot.sum()
    return RunMetrics(entropy, distinct, gap, satisfied / n_robot, ties / n_robot, eaten)


def _mean(v: np.ndarray):
    v = v[~np.isnan(v)]
    return round(float(v.mean()), 6) if len(v) else None


def _sd(v: np.ndarray) -> float:
    v = v[~np.isnan(v)]
    return float(v.std(ddof=1)) if len(v) > 1 else 0.0


@dataclass
class SweepResult:
    ks: list[int]
    users: list[str]
    runs: dict[str, RunMetrics]  # per user model

    def rows(self) -> list[dict]:
        """The JSON rows: one per (k, user), each metric averaged over seeds."""
        out = []
        for i, k in enumerate(self.ks):
            for u in self.users:
                m = self.runs[u]
                out.append({"k": k, "user": u, **{key: _mean(getattr(m, key)[i]) for key in METRICS}})
        return out

    def curve(self, user: str, key: str) -> tuple[list, list]:
        """(mean, sd over seeds) of one metric against k, for plotting."""
        a = getattr(self.runs[user], key)
        return [_mean(a[i]) for i in range(len(self.ks))], [_sd(a[i]) for i in range(len(self.ks))]


def sweep(n_options: int, ks, users, seeds, days: int, share: Fraction, progress=None) -> SweepResult:
    check_size(ks, seeds, n_options)
    runs = {}
    for u in users:
        runs[u] = simulate(u, n_options, ks, seeds, days, share)
        if progress:
            progress()
    return SweepResult(list(ks), list(users), runs)


def recommend(result: SweepResult) -> dict:
    """The k with the highest satisfaction averaged over the user models swept (the robot
    does not know which kind of user it lives with), with the ks within one standard error
    of it (the same people serve every k, so the error is that of the per-seed mean over
    models), each model's own best k and how often the tie-break decided at that k."""
    per_seed = np.mean([result.runs[u].satisfied for u in result.users], axis=0)  # (K, S)
    mean = per_seed.mean(axis=1)
    n_seeds = per_seed.shape[1]
    se = per_seed.std(axis=1, ddof=1) / np.sqrt(n_seeds) if n_seeds > 1 else np.zeros(len(mean))
    best = int(mean.argmax())
    close = [k for k, m in zip(result.ks, mean) if m >= mean[best] - se[best]]
    k = result.ks[best]
    own = []
    for u in result.users:
        s = result.runs[u].satisfied.mean(axis=1)
        own.append(f"{u} {'any' if s.max() - s.min() < 1e-12 else result.ks[int(s.argmax())]}")
    ties = float(np.mean([result.runs[u].ties[best].mean() for u in result.users]))
    near = _span(close)
    why = (
        f"k={k} gives the highest satisfaction averaged over {', '.join(result.users)}: "
        f"{mean[best]:.3f} of robot-chosen days (k {near} within one standard error, {se[best]:.3f}); "
        f"each model's own best k: {', '.join(own)}; at k={k} the least-eaten set was a tie on "
        f"{ties:.0%} of robot-chosen days"
    )
    return {"k": k, "why": why}


def _span(ks: list[int]) -> str:
    """[4, 5, 6, 7] -> '4..7'; [3, 5] -> '3, 5'."""
    if len(ks) > 1 and ks == list(range(ks[0], ks[-1] + 1)):
        return f"{ks[0]}..{ks[-1]}"
    return ", ".join(map(str, ks))


PANELS = (
    ("variety_entropy", "variety: entropy of what was eaten (bits)"),
    ("distinct_per_30_days", "distinct options per 30 days"),
    ("repeat_gap_days", "mean days before an option is eaten again"),
    ("satisfied", "share of robot-chosen days satisfied"),
    ("ties", "share of robot-chosen days decided by the tie-break"),
)


def plot(result: SweepResult, path, recommended: int, title: str) -> None:
    """PNG: each metric against k, one line per user model (mean ± sd over seeds);
    dotted: the paper's k = 5; dashed: the recommended k."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(14, 7.2))
    flat = axes.ravel()
    for ax, (key, label) in zip(flat, PANELS):
        for u in result.users:
            mean, sd = result.curve(u, key)
            xs = [k for k, m in zip(result.ks, mean) if m is not None]
            ys = [m for m in mean if m is not None]
            err = [s for s, m in zip(sd, mean) if m is not None]
            ax.errorbar(xs, ys, yerr=err, marker="o", ms=3, capsize=2, label=u)
        ax.axvline(PAPER_K, color="grey", ls=":", lw=1)
        ax.axvline(recommended, color="black", ls="--", lw=1)
        ax.set_xlabel("STM window k (days)")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
    handles, labels = flat[0].get_legend_handles_labels()
    flat[-1].axis("off")
    flat[-1].legend(handles, labels, loc="center", title="user model")
    flat[-1].text(0.5, 0.12, f"dotted: the paper's k = {PAPER_K}\ndashed: recommended k = {recommended}",
                  ha="center", transform=flat[-1].transAxes, fontsize=9)
    fig.suptitle(title)
    fig.tight_layout()
    from breakfast_cli.base.outputs import save_figure

    try:
        save_figure(fig, path, "--plot", dpi=100)  # staged beside it, renamed when complete; exactly this name
    finally:
        plt.close(fig)
