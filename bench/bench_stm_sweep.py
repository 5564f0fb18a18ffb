"""The STM sweep's run time, and how the variety seeker's best k follows its satiation (prints figures; asserts nothing).

1. The issue's full command, ``breakfast reproduce stm-sweep --k 1..14 --users
   habitual,variety,uniform,drifting --days 90 --seeds 0..29 --json``, timed as a fresh
   process (start-up, imports and the sweep), median of --repeat runs; with --plot on top.
2. The sweep alone in this process (1,680 runs x 90 days), best of --repeat, and the same
   at ten times the days (the cost is linear in days: one numpy step per day).
3. Sensitivity: the variety seeker's best k (highest satisfied share) against the share of
   satiation it keeps per day (its half-life), every other parameter as in users.py.

    .venv/bin/python bench/bench_stm_sweep.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import subprocess
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

from breakfast_cli.experiments import stm_sweep as sw
from breakfast_cli.experiments.users import MODELS
from _common import best_of

COMMAND = ["reproduce", "stm-sweep", "--k", "1..14", "--users", "habitual,variety,uniform,drifting",
           "--days", "90", "--seeds", "0..29", "--json"]
USERS = ["habitual", "variety", "uniform", "drifting"]


def wall(args, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "breakfast_cli", *args], check=True, capture_output=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    ks, seeds, share = list(range(1, 15)), list(range(30)), Fraction(1, 5)

    print(f"1. full command, fresh process (median of {a.repeat}):")
    print(f"   breakfast {' '.join(COMMAND)}: {wall(COMMAND, a.repeat):.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        print(f"   ... --plot FILE: {wall(COMMAND + ['--plot', str(Path(tmp) / 's.png')], a.repeat):.2f} s")

    print(f"2. the sweep alone, in-process (best of {a.repeat}):")
    for days in (90, 900):
        t = best_of(lambda: sw.sweep(7, ks, USERS, seeds, days, share), a.repeat)
        runs = len(ks) * len(USERS) * len(seeds)
        print(f"   {runs} runs x {days} days: {t:.3f} s ({t / days * 1e3:.2f} ms per simulated day, all runs at once)")

    print("3. the variety seeker's best k against its satiation retention (30 seeds, 90 days, paper-7):")
    print("   retention  half-life (days)  best k  satisfied at best  satisfied at k=5")
    for keep in (0.5, 0.6, 0.75, 0.85, 0.9, 0.95):
        model = dataclasses.replace(MODELS["variety"], name="variety", retention=keep)
        m = sw.simulate(model, 7, ks, seeds, 90, share)
        sat = m.satisfied.mean(axis=1)
        best = int(sat.argmax())
        half = np.log(0.5) / np.log(keep)
        print(f"   {keep:9.2f}  {half:16.1f}  {ks[best]:6d}  {sat[best]:17.3f}  {sat[ks.index(5)]:16.3f}")


if __name__ == "__main__":
    main()
