"""Benchmark: Experiment 1 (`simulate-days --sim`, 15 days) per robot and household, for one or
two checkouts side by side, with what the robot believed beside what was true.

    .venv/bin/python bench/bench_exp1.py [--seeds 0..9] [--days 15] [--workers 2]
        [--configs realistic:tidy,realistic:cluttered] [--no-recovery] [--before DIR] [--json]

    # issue 29's closing note (what fits on a loaded 2-core machine):
    git worktree add --detach /tmp/before a6bf188
    .venv/bin/python bench/bench_exp1.py --seeds 0..2 --days 5 --workers 1 --before /tmp/before

`--before DIR`: a git worktree of another version (`git worktree add /tmp/main-before <commit>`);
its package is imported from DIR with this interpreter (nothing installed there), and the
same command runs on the same seeds.  Printed per checkout and configuration: correct
setups per seed and their mean out of 15, PE / ME / GE per object beside the paper's Table
II, the localisation error over every setup's belief checks (mean of the setups' means, and
the 95th percentile of the setups' worst, and the worst), the CPU seconds per setup
(with the world in a driver process of its own: the mind's and the world's apart), the contacts on what the robot must not touch when the JSON has them, and the
median simulated seconds per setup.  Outcomes are deterministic per seed, so a figure
measured once stands until the code changes.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from _common import ROOT, checkout, checkout_env


def run(tree: Path, robot: str, household: str, seeds: str, workers: int, recovery: bool, days: int = 15) -> dict:
    cmd = [sys.executable, "-m", "breakfast_cli", "simulate-days", "--sim", "--days", str(days), "--stm-every", "5",
           "--stm-days", "5", "--preset", "paper-7", "--seeds", seeds, "--workers", str(workers), "--robot", robot,
           "--household", household, "--json"]
    if not recovery:
        cmd.append("--no-recovery")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True, env=checkout_env(tree), cwd=str(tree)).stdout
    return summarise(json.loads(out))


def _p95(values) -> float:
    """The 95th percentile, linear between the nearest ranks (numpy's default)."""
    v = sorted(values)
    k = 0.95 * (len(v) - 1)
    lo = int(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def _cpu(days: list[dict]) -> dict:
    """Mean CPU seconds per setup, and its split across the mind's and the world's processes
    when the run had the world apart (the JSON's timing block then has both)."""
    t = [d.get("timing", {}) for d in days]
    cpu = {"per_setup": round(statistics.mean(x["cpu_seconds"] for x in t), 2)}
    if all("world_cpu_seconds" in x for x in t):
        cpu.update({"mind": round(statistics.mean(x["mind_cpu_seconds"] for x in t), 2),
                    "world": round(statistics.mean(x["world_cpu_seconds"] for x in t), 2),
                    "port": round(statistics.mean(x["port_cpu_seconds"] for x in t), 3),
                    "round_trips": round(statistics.mean(x["round_trips"] for x in t))})
    return cpu


def summarise(doc: dict) -> dict:
    days = [d for r in doc["runs"] for d in r["days"]]
    loc = [d["robot"]["localisation_error_m"] for d in days]
    contacts = [d["contacts"] for d in days if "contacts" in d]
    row = {"per_seed": doc["accuracy"]["per_seed"], "mean_correct": doc["accuracy"]["mean_correct"],
           "days": doc["accuracy"].get("days", len(days) // max(1, len(doc["runs"]))),
           "objects": {o["object"]: {k: o[k] for k in ("occurrences", "pe", "me", "ge", "paper")} for o in doc["objects"]},
           "localisation_error_m": {"mean": round(statistics.mean(x["mean"] for x in loc), 4),
                                    "p95": round(_p95([x["max"] for x in loc]), 4),
                                    "max": round(max(x["max"] for x in loc), 4)},
           "median_sim_seconds": doc["timing"]["median_sim_seconds"], "cpu_seconds": _cpu(days)}
    if contacts:
        row["contacts_per_setup"] = {k: round(statistics.mean(c[k] for c in contacts), 2) for k in contacts[0]}
    return row


def show(label: str, config: str, row: dict) -> None:
    print(f"{label:7s} {config:22s} correct {row['mean_correct']:.1f}/{row['days']} (per seed {', '.join(row['per_seed'])})")
    for name, o in row["objects"].items():
        p = o["paper"]
        print(f"          {name:8s} PE {o['pe']:>7s}  ME {o['me']:>7s}  GE {o['ge']:>7s}   "
              f"(paper {p['pe']}, {p['me']}, {p['ge']})")
    le = row["localisation_error_m"]
    extra = f"  contacts/setup {row['contacts_per_setup']}" if "contacts_per_setup" in row else ""
    print(f"          localisation error mean {le['mean'] * 100:.2f} cm, p95 of the setups' worst "
          f"{le['p95'] * 100:.1f} cm, worst {le['max'] * 100:.1f} cm; "
          f"{row['median_sim_seconds']:.0f} sim s/setup{extra}")
    cpu = row["cpu_seconds"]
    split = (f" (mind {cpu['mind']:.1f} + world {cpu['world']:.1f}; port {cpu['port']:.2f} s over "
             f"{cpu['round_trips']} round trips)" if "world" in cpu else " (one process)")
    print(f"          CPU per setup {cpu['per_setup']:.1f} s{split}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0..9")
    ap.add_argument("--days", type=int, default=15)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--configs", default="realistic:tidy,realistic:cluttered")
    ap.add_argument("--no-recovery", action="store_true")
    ap.add_argument("--before", type=Path, default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    trees = ([("before", checkout(args.before))] if args.before else []) + [("after", ROOT)]
    results = {}
    for config in args.configs.split(","):
        robot, household = config.split(":")
        for label, tree in trees:
            row = run(tree, robot, household, args.seeds, args.workers, not args.no_recovery, args.days)
            results.setdefault(config, {})[label] = row
            if not args.json:
                show(label, config + ("" if not args.no_recovery else " no-recovery"), row)
    if args.json:
        print(json.dumps(results, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
