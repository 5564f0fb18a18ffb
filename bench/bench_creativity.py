"""Creativity benchmarks (prints figures; asserts nothing).

1. Throughput of the full pipeline, sample -> threshold -> novelty check -> repair, on the
   large-20 memory, in breakfasts per second, measured in the same run beside raw
   ``numpy.random.Generator.multivariate_normal`` sampling of the same dimension and
   covariance (Sigma + jitter * I).  Aim: at least a quarter of the raw rate.
2. Rule learning (and compiling the repairer) on a synthetic memory of 2,000 breakfasts
   over a synthetic catalog of 200 objects.  Aim: under 1 s.
3. One ``surprise()`` call end to end on paper-7 (fit, sample, repair), for scale.

    .venv/bin/python bench/bench_creativity.py [--n 200000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from breakfast_cli.creativity import DEFAULT_JITTER, Creator, Repairer, learn_rules, surprise
from breakfast_cli.house.catalog import Catalog, CatalogObject, load_catalog
from breakfast_cli.house.resources import preset_path
from breakfast_cli.memory.episodic import load_preset
from _common import best_of


def synthetic_catalog(n_foods: int, n_utensils: int) -> Catalog:
    obj = lambda n, k: CatalogObject(n, k, True, "box", (0.1, 0.1, 0.1), (0.5, 0.5, 0.5), 0.1)  # noqa: E731
    return Catalog(
        tuple([obj(f"food{i}", "food") for i in range(n_foods)] + [obj(f"utensil{i}", "utensil") for i in range(n_utensils)]),
        "<synthetic>",
    )


def synthetic_memory(cat: Catalog, n: int, rng) -> list[tuple[str, ...]]:
    """n distinct breakfasts: 1-4 foods, 1-3 utensils (so every food takes the P(j|l) path), popularity-skewed."""
    foods, utensils = cat.foods, cat.utensils
    pf = 1.0 / np.arange(1, len(foods) + 1)
    pu = 1.0 / np.arange(1, len(utensils) + 1)
    pf, pu = pf / pf.sum(), pu / pu.sum()
    out = set()
    while len(out) < n:
        f = rng.choice(foods, size=rng.integers(1, 5), replace=False, p=pf)
        u = rng.choice(utensils, size=rng.integers(1, 4), replace=False, p=pu)
        out.add(cat.canonical(list(f) + list(u)))
    return sorted(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=200_000, help="samples per timed batch")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    cat = load_catalog()
    memory = [b.items for b in load_preset(preset_path("large-20"), cat)]
    creator = Creator(memory, cat, DEFAULT_JITTER)
    cov = creator.sampler.cov
    mean = creator.sampler.mean
    n = args.n
    rng_raw, rng_pipe = np.random.default_rng(0), np.random.default_rng(0)

    t_raw = best_of(lambda: rng_raw.multivariate_normal(mean, cov, size=n), args.repeat)
    t_pipe = best_of(lambda: creator.run(n, rng_pipe).counts(), args.repeat)
    t_sample = best_of(lambda: creator.sampler.sample_sets(n, rng_pipe), args.repeat)
    raw_rate, pipe_rate = n / t_raw, n / t_pipe
    print(f"1. large-20 (d = {len(cat)}, jitter {DEFAULT_JITTER:g}), batches of {n:,}, best of {args.repeat}:")
    print(f"   raw numpy multivariate_normal          {raw_rate:>12,.0f} samples/s")
    print(f"   our sampling + threshold only          {n / t_sample:>12,.0f} samples/s")
    print(f"   sample->threshold->novelty->repair     {pipe_rate:>12,.0f} breakfasts/s")
    print(f"   pipeline / raw                          {pipe_rate / raw_rate:>11.2f}x   (aim >= 0.25)")
    counts = creator.run(n, np.random.default_rng(1)).counts()
    print(f"   (one batch: {counts})")

    rng = np.random.default_rng(0)
    big_cat = synthetic_catalog(100, 100)
    big = synthetic_memory(big_cat, 2000, rng)
    t_rules = best_of(lambda: learn_rules(big, big_cat), 3)
    graph = learn_rules(big, big_cat)
    t_compile = best_of(lambda: Repairer(graph), 3)
    n_alts = sum(len(c) for _, _, c in graph.requirements())
    print("2. rule learning, 2,000 breakfasts over 200 objects (100 foods, 100 utensils), best of 3:")
    print(f"   learn_rules                             {t_rules * 1000:>9.1f} ms   (aim < 1000 ms)")
    print(f"   compile Repairer                        {t_compile * 1000:>9.1f} ms")
    print(f"   ({len(graph.rules)} foods with rules, {n_alts} alternative combinations)")

    paper7 = [b.items for b in load_preset(preset_path("paper-7"), cat)]
    t_one = best_of(lambda: surprise(paper7, cat, seed=0), args.repeat)
    t_ten = best_of(lambda: surprise(paper7, cat, seed=0, count=10), args.repeat)
    print("3. surprise() end to end on paper-7 (fit + sample + repair), best of", args.repeat)
    print(f"   count=1                                 {t_one * 1000:>9.2f} ms")
    print(f"   count=10                                {t_ten * 1000:>9.2f} ms")


if __name__ == "__main__":
    main()
