"""Experiment 1 in the simulated household over many seeds, and the --workers speed-up.

    .venv/bin/python bench/bench_experiment1.py [--seeds 0..9] [--days 15] [--workers 2] [--speedup-seeds 0..1]

Prints (1) setup accuracy per seed and on average beside the paper's 10/15, per-object error
rates beside Table II, and why objects failed (the executor's own notes), from one run of
all seeds on --workers processes; (2) the wall time of the same small protocol on 1 worker and
on 2 workers, measured one after the other in this run, and their ratio.
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> None:
    from breakfast_cli.command_line.support import parse_seed_range
    from breakfast_cli.experiments import paper_tables as pt
    from breakfast_cli.experiments.robot_runs import simulate
    from breakfast_cli.sessions.app_state import AppState

    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="0..9")
    ap.add_argument("--days", type=int, default=15)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--speedup-seeds", default="0..1")
    ap.add_argument("--speedup-days", type=int, default=5)
    args = ap.parse_args()
    state = AppState()
    catalog = state.catalog

    seeds = parse_seed_range(args.seeds)
    t0 = time.monotonic()
    runs = simulate(state, seeds, args.days, workers=args.workers)
    total = time.monotonic() - t0
    acc = pt.setup_accuracy(runs)
    timing = pt.timing(runs)
    print(f"Experiment 1: {len(seeds)} seeds x {args.days} days on {args.workers} workers, {total:.0f} s wall in all")
    print(f"  correct setups per seed: {' '.join(acc['per_seed'])}")
    print(f"  mean {acc['mean_correct']:.2f}/{acc['days']} (paper {acc['paper']})")
    print(f"  median per setup: {timing['median_wall_seconds']:.1f} wall s, {timing['median_sim_seconds']:.0f} simulated s")
    print(f"  {'object':8s} {'n':>4s} {'PE':>7s} {'ME':>7s} {'GE':>7s}   paper PE, ME, GE")
    for r in pt.table2(runs, catalog):
        p = r["paper"]
        print(f"  {r['object']:8s} {r['occurrences']:4d} {r['pe']:>7s} {r['me']:>7s} {r['ge']:>7s}   {p['pe']}, {p['me']}, {p['ge']}")
    reasons = collections.Counter(
        (o["item"], o.get("reason") or "?") for run in runs for d in run for o in d["objects"] if o["me"] and not o["user_fetch"]
    )
    if reasons:
        print("  why objects were not delivered (the executor's notes):")
        for (item, why), n in reasons.most_common(12):
            print(f"    {n:3d} x {item}: {why}")
    walls = [d["wall_seconds"] for run in runs for d in run if sum(not o["user_fetch"] for o in d["objects"]) == 4]
    if walls:
        print(f"  setups with 4 graspable objects: median {statistics.median(walls):.1f} wall s (n={len(walls)})")

    small = parse_seed_range(args.speedup_seeds)
    t1 = time.monotonic()
    simulate(state, small, args.speedup_days, workers=1)
    one = time.monotonic() - t1
    t2 = time.monotonic()
    simulate(state, small, args.speedup_days, workers=2)
    two = time.monotonic() - t2
    print(f"--workers speed-up (per setup) on {len(small)} seeds x {args.speedup_days} days: 1 worker {one:.1f} s, 2 workers {two:.1f} s, "
          f"x{one / two:.2f}")


if __name__ == "__main__":
    main()
