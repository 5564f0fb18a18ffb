"""The paper's simulated creativity experiments, and two measures beyond them.

* ``reproduce``: per seed, draw N raw pseudo-LVs from the memory's Gaussian and
  count, as the paper does (Experiment 2, "Simulated Experiments"):
  same_as_memory (raw set equals a stored breakfast: discarded),
  invalid_repaired (the rest that broke a rule and were repaired),
  duplicates (repeats among the new ones), distinct_new.
  Two outcomes the paper does not mention are counted apart, never hidden:
  no_food (a raw set with no food: nothing to repair, discarded) and
  repaired_into_memory (repair turned it into a stored breakfast: not new).
  So N = same + no_food + repaired_into_memory + duplicates + distinct_new.
* ``jitter_sweep``: the same counts, and leave-one-out recall, per jitter.
* ``loo_recall``: hold one taught breakfast out, learn from the rest, draw N
  surprises' worth of samples through the full pipeline; is the held-out one
  re-created?  A plausibility measure: a method that can re-invent a
  breakfast the user really eats makes plausible breakfasts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_JITTERS, MAX_SAMPLES
from breakfast_cli.creativity.create import Creator
from breakfast_cli.creativity.sampler import DEFAULT_JITTER, row_keys
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.memory.encoding import encode_many

PRESETS = ("paper-7", "large-20", "unconventional-12")
COUNTS = ("same_as_memory", "invalid_repaired", "duplicates", "distinct_new")
EXTRA = ("no_food", "repaired_into_memory")
# The paper's figures (None: not reported).  large-20's "invalid corrected" is 113 of the 135 that
# were not the same as memory (the text then says "out of the 113 new ... 36 duplicates", but
# 200 - 65 - 36 = 99 only works with 135 new).
PAPER = {
    "paper-7": {"samples": 50, "same_as_memory": 27, "invalid_repaired": 7, "duplicates": 6, "distinct_new": 17},
    "large-20": {"samples": 200, "same_as_memory": 65, "invalid_repaired": 113, "duplicates": 36, "distinct_new": 99},
    "unconventional-12": {"samples": 50, "same_as_memory": None, "invalid_repaired": None, "duplicates": None, "distinct_new": 25},
}
DEFAULT_SWEEP = (0.0, 1e-4, 3e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.3)


def load_presets(names, catalog: Catalog) -> dict[str, list[tuple[str, ...]]]:
    """Item tuples of each preset, by name ('all' for the three of the paper)."""
    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.memory.episodic import load_preset

    chosen: list[str] = []
    for n in names or ["all"]:
        for m in PRESETS if n == "all" else [n]:
            if m not in chosen:
                chosen.append(m)
    return {n: [b.items for b in load_preset(preset_path(n), catalog)] for n in chosen}


def check_samples(samples) -> None:
    if samples is not None and (isinstance(samples, bool) or not isinstance(samples, int) or samples < 1):
        raise BreakfastError(f"--samples must be a whole number >= 1 (got {samples})")
    if samples is not None and samples > MAX_SAMPLES:
        raise BreakfastError(f"--samples must be at most {MAX_SAMPLES} (got {samples})")


def default_samples(preset: str) -> int:
    return PAPER.get(preset, {}).get("samples", 50)


def reproduce(memory, catalog: Catalog, samples: int, seeds, jitter: float = DEFAULT_JITTER, progress=None) -> dict:
    """{"samples", "runs": [{"seed", counts...}], "reachable_new"} for one memory (reachable_new:
    how many distinct new breakfasts the memory can give at all, None when too many to count)."""
    check_samples(samples)
    creator = Creator(memory, catalog, jitter)
    reachable = creator.reachable_new()
    runs = []
    for seed in seeds:
        counts = creator.run(samples, np.random.default_rng(seed)).counts()
        runs.append({"seed": int(seed), **counts})
        if progress:
            progress()
    return {"samples": samples, "runs": runs, "reachable_new": reachable}


def summarise(runs: list[dict], key: str) -> tuple[float, float]:
    """(mean, sd) over runs (sd with ddof=1; 0 for one run)."""
    v = np.array([r[key] for r in runs], dtype=float)
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


@dataclass
class LooResult:
    """Leave-one-out recall, for the raw thresholded samples and after the full pipeline."""

    recall: float  # mean over seeds of the fraction of held-out breakfasts re-created (after repair)
    recall_sd: float  # sd over seeds of that fraction
    raw_recall: float  # the same for raw thresholded samples (the Gaussian alone, before rules)
    raw_recall_sd: float
    hit_rate: float  # mean fraction of samples whose repaired set equals the held-out breakfast
    raw_hit_rate: float  # mean fraction of raw samples equal to it
    per_breakfast: list[float]  # fraction of seeds in which each held-out breakfast was re-created (after repair)
    raw_per_breakfast: list[float]


def loo_recall(memory, catalog: Catalog, samples: int, seeds, jitter: float = DEFAULT_JITTER, progress=None) -> LooResult:
    """Leave-one-out recall of the full pipeline (sample, threshold, drop same/no-food, repair)."""
    check_samples(samples)
    memory = [tuple(m) for m in memory]
    if len(memory) < 3:
        raise BreakfastError("leave-one-out needs at least 3 taught breakfasts (2 left to learn from)")
    seeds = list(seeds)
    found = np.zeros((len(seeds), len(memory)), dtype=bool)
    hits = np.zeros((len(seeds), len(memory)))
    raw_found, raw_hits = found.copy(), hits.copy()
    for i, held in enumerate(memory):
        creator = Creator(memory[:i] + memory[i + 1 :], catalog, jitter)
        key = row_keys(encode_many([held], catalog) > 0.5)[0]
        for s, seed in enumerate(seeds):
            b = creator.run(samples, np.random.default_rng(seed))
            match = b.candidate & (b.keys == key)
            found[s, i] = match.any()
            hits[s, i] = match.mean()
            raw_match = row_keys(b.raw) == key
            raw_found[s, i] = raw_match.any()
            raw_hits[s, i] = raw_match.mean()
        if progress:
            progress()
    sd = lambda v: float(v.std(ddof=1)) if len(seeds) > 1 else 0.0  # noqa: E731
    per_seed, raw_per_seed = found.mean(axis=1), raw_found.mean(axis=1)
    return LooResult(
        float(per_seed.mean()),
        sd(per_seed),
        float(raw_per_seed.mean()),
        sd(raw_per_seed),
        float(hits.mean()),
        float(raw_hits.mean()),
        [float(v) for v in found.mean(axis=0)],
        [float(v) for v in raw_found.mean(axis=0)],
    )


def jitter_sweep(memory, catalog: Catalog, jitters, samples: int, seeds, loo_samples: int = 50, progress=None) -> list[dict]:
    """Per jitter: same-as-memory rate, distinct new (mean, sd) and leave-one-out recall."""
    seeds = list(seeds)
    rows = []
    for j in jitters:
        rep = reproduce(memory, catalog, samples, seeds, j)
        loo = loo_recall(memory, catalog, loo_samples, seeds, j)
        same, same_sd = summarise(rep["runs"], "same_as_memory")
        dn, dn_sd = summarise(rep["runs"], "distinct_new")
        rows.append(
            {
                "jitter": float(j),
                "same_as_memory_rate": same / samples,
                "same_as_memory_rate_sd": same_sd / samples,
                "distinct_new": dn,
                "distinct_new_sd": dn_sd,
                "loo_recall": loo.recall,
                "loo_recall_sd": loo.recall_sd,
                "loo_recall_se": loo.recall_sd / np.sqrt(len(seeds)),
                "loo_hit_rate": loo.hit_rate,
                "loo_raw_recall": loo.raw_recall,
                "loo_raw_recall_sd": loo.raw_recall_sd,
                "loo_raw_hit_rate": loo.raw_hit_rate,
            }
        )
        if progress:
            progress()
    return rows


def choose_jitter(sweeps: dict[str, list[dict]]) -> dict:
    """The evidence for the default jitter: mean leave-one-out recall (after repair) over the
    swept presets, with its standard error (presets independent: sqrt(sum se^2) / P).
    ``argmax``: the best jitter; ``one_se``: the largest jitter within one standard error of
    the best (the one-standard-error rule: among equally good, the better-conditioned).

    Both are taken over j > 0 when the grid has any: with j = 0 the Gaussian is degenerate, its
    samples never leave the affine span of memory, so sets the learned rules allow (and
    ``surprise`` reports as reachable) can have probability 0.  ``argmax_with_zero`` is the
    best over the whole grid, for the record."""
    tables = list(sweeps.values())
    jitters = [r["jitter"] for r in tables[0]]
    mean = np.array([np.mean([rows[i]["loo_recall"] for rows in tables]) for i in range(len(jitters))])
    se = np.array([np.sqrt(sum(rows[i]["loo_recall_se"] ** 2 for rows in tables)) / len(tables) for i in range(len(jitters))])
    candidates = [i for i, j in enumerate(jitters) if j > 0] or list(range(len(jitters)))
    best = max(candidates, key=lambda i: mean[i])
    ok = [i for i in candidates if mean[i] >= mean[best] - se[best]]
    one_se = max(ok, key=lambda i: jitters[i])
    return {
        "jitters": jitters,
        "mean_loo_recall": [float(v) for v in mean],
        "se": [float(v) for v in se],
        "argmax": jitters[best],
        "one_se": jitters[one_se],
        "argmax_with_zero": jitters[int(mean.argmax())],
    }


def parse_jitters(text: str) -> list[float]:
    from breakfast_cli.creativity.sampler import check_jitter

    parts = [p.strip() for p in text.split(",")]
    if not parts or any(not p for p in parts):
        raise BreakfastError(f"--jitters must be a comma-separated list of numbers (got '{text[:40]}')")
    if len(parts) > MAX_JITTERS:
        raise BreakfastError(f"--jitters lists {len(parts)} values; at most {MAX_JITTERS}")
    return [check_jitter(p) for p in parts]


def plot_sweep(sweeps: dict[str, list[dict]], path) -> None:
    """PNG: same-as-memory rate, distinct new and LOO recall against jitter, one line per preset."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    panels = [
        ("same_as_memory_rate", "same-as-memory rate"),
        ("distinct_new", "distinct new (paper's N samples)"),
        ("loo_recall", "leave-one-out recall (dashed: raw samples)"),
    ]
    for ax, (key, title) in zip(axes, panels):
        for preset, rows in sweeps.items():
            xs = [max(r["jitter"], 1e-5) for r in rows]
            ys = [r[key] for r in rows]
            sd_key = f"{key}_sd"
            err = [r.get(sd_key, 0.0) for r in rows]
            line = ax.errorbar(xs, ys, yerr=err, marker="o", capsize=2, label=preset)
            if key == "loo_recall":
                raw = [r["loo_raw_recall"] for r in rows]
                ax.plot(xs, raw, ls="--", marker=".", color=line[0].get_color(), alpha=0.6)
        ax.axvline(DEFAULT_JITTER, color="grey", ls=":", lw=1)
        ax.set_xscale("log")
        ax.set_xlabel("jitter (0 drawn at 1e-5)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Effect of the covariance jitter (mean ± sd over seeds; dotted: default)")
    fig.tight_layout()
    from breakfast_cli.base.outputs import save_figure

    try:
        save_figure(fig, path, "--plot", dpi=110)  # staged beside it, renamed when complete; exactly this name
    finally:
        plt.close(fig)


def cell(result: dict, key: str):
    """(mean, sd, the paper's figure or None) of one count for one preset's runs; the paper's
    figure only where the run used the paper's N."""
    paper = PAPER.get(result["preset"], {})
    theirs = paper.get(key) if paper.get("samples") == result["samples"] else None
    m, sd = summarise(result["runs"], key)
    return m, sd, theirs


def markdown_table(results: list[dict]) -> str:
    """The reproduce table as Markdown (for `reproduce all` reports): one column per preset,
    ours as mean ± sd over the runs, the paper's figure in brackets where N is the paper's.
    ``results``: the `reproduce creativity --json` list."""
    head = "| per run | " + " | ".join(f"{r['preset']}, N={r['samples']}" for r in results) + " |"
    lines = [head, "|---" * (len(results) + 1) + "|"]
    for key in COUNTS + EXTRA:
        cells = []
        for r in results:
            m, sd, theirs = cell(r, key)
            cells.append(f"{m:.1f} ± {sd:.1f}" + (f" **[{theirs}]**" if theirs is not None else ""))
        label = key.replace("_", " ") + (" (not in paper)" if key in EXTRA else "")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
