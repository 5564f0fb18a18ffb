"""Benchmark: breakfast setups in the simulated household, wall and simulated seconds.

    .venv/bin/python bench/bench_setup.py [--runs N] [--seed S] [--json]

Each run builds the household (seeded), plans a breakfast of 4 graspable objects, executes
it with the shipped detector and scores the outcomes.  Prints the median and spread of wall
seconds per setup (target: <= 10 s on 2 cores) beside the simulated seconds of the same
runs (the paper: ~4 minutes per setup on the real Fetch), and per-object error counts.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from _common import BREAKFASTS, random_four  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--random", action="store_true",
                    help="a seeded random 4 of the catalog's graspable objects per run instead of the fixed list")
    args = ap.parse_args(argv)

    from breakfast_cli.catalog import load_catalog
    from breakfast_cli.scene import load_scene
    from breakfast_cli.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    t0 = time.monotonic()
    detect = default_detector(catalog)
    load_s = time.monotonic() - t0
    rows, per_object = [], {}
    for k in range(args.runs):
        seed = args.seed + k
        items = random_four(catalog, scene, seed) if args.random else BREAKFASTS[k % len(BREAKFASTS)]
        r = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect)
        rows.append({"seed": seed, "items": items, **r.to_json()})
        for o in r.objects:
            c = per_object.setdefault(o.item, {"n": 0, "pe": 0, "me": 0, "ge": 0})
            c["n"] += 1
            c["pe"] += o.pe
            c["me"] += o.me
            c["ge"] += o.ge
        if not args.json:
            bad = [f"{o.item}({'P' if o.pe else ''}{'M' if o.me else ''}{'G' if o.ge else ''}: {o.reason or '-'})"
                   for o in r.objects if o.me or o.pe or o.ge]
            print(f"seed {seed:3d} {','.join(items):32s} correct={str(r.correct):5s} "
                  f"wall {r.wall_seconds:5.2f} s  sim {r.sim_seconds:6.1f} s  {' '.join(bad)}", flush=True)
    walls = [r["wall_seconds"] for r in rows]
    sims = [r["sim_seconds"] for r in rows]
    summary = {
        "runs": len(rows),
        "graspable_per_setup": 4,
        "correct": sum(r["correct"] for r in rows),
        "wall_seconds_median": round(statistics.median(walls), 2),
        "wall_seconds_min": round(min(walls), 2),
        "wall_seconds_max": round(max(walls), 2),
        "sim_seconds_median": round(statistics.median(sims), 1),
        "speedup_vs_paper_240s": round(240.0 / statistics.median(walls), 1),
        "detector_load_seconds": round(load_s, 2),
        "per_object": per_object,
    }
    if args.json:
        print(json.dumps({"summary": summary, "runs": rows}, indent=1))
    else:
        print(f"\n{summary['correct']}/{summary['runs']} setups correct; wall per setup median "
              f"{summary['wall_seconds_median']} s (min {summary['wall_seconds_min']}, max "
              f"{summary['wall_seconds_max']}); simulated median {summary['sim_seconds_median']} s; "
              f"{summary['speedup_vs_paper_240s']}x faster than the paper's ~4 min")
        for name, c in sorted(per_object.items()):
            print(f"  {name:10s} n={c['n']:2d}  PE {c['pe']}/{c['n']}  ME {c['me']}/{c['n']}  GE {c['ge']}/{c['n']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
