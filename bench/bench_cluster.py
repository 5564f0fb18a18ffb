"""Experiment 1 as (seed, day) tasks on every engine: wall times, Dask's overhead, identity.

    .venv/bin/python bench/bench_cluster.py [--seeds 0..7] [--days 15] [--speedup-seeds 0..1]
                                            [--speedup-days 15] [--previous DIR] [--skip-engines | --skip-speedup]

Prints, from runs made one after the other in this process (each through the real CLI), each
figure as soon as it is measured:

0. issue 9's figure: 2 workers against 1 on a --speedup-days protocol over --speedup-seeds,
   side by side (and, with --previous DIR, a checkout of the previous main, its per-seed pool);
1. the protocol over --seeds x --days on: 1 local worker; the local pool with 2; a Dask
   LocalCluster with 2 workers; 2 shards run one after the other, then merged.  Wall time
   of each, time per task spent outside the setup itself, and whether every JSON is the
   same as the 1-worker run's apart from wall times;
2. Dask's own cost: LocalCluster start-up and the round trip of an empty task;
3. a projection for 100 seeds (1,500 setups) on 10, 100 and 1,000 cores, from the measured
   per-setup times (resampled) with the measured per-task overhead, tasks handed out in
   submission order as Dask does.

The machine may be shared: the per-setup figures are medians, the wall times single runs, and each
run's "cores used" (its CPU seconds over its wall seconds) shows how much of the machine it got.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import ROOT, checkout_env

sys.path.insert(0, str(ROOT))
BREAKFAST = [sys.executable, "-m", "breakfast_cli"]


def strip_wall(doc):
    if isinstance(doc, dict):
        return {k: strip_wall(v) for k, v in doc.items() if k not in ("wall_seconds", "median_wall_seconds", "speedup_vs_paper")}
    if isinstance(doc, list):
        return [strip_wall(v) for v in doc]
    return doc


CPU = {}  # wall time of a run -> CPU seconds it used (all its processes)


def children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cli(*args) -> tuple[float, dict]:
    """Run `breakfast ARGS --json`; its wall time and JSON (CPU seconds recorded in CPU[wall])."""
    c0, t0 = children_cpu(), time.monotonic()
    proc = subprocess.run([*BREAKFAST, *map(str, args), "--json"], capture_output=True, text=True, cwd=ROOT)
    wall = time.monotonic() - t0
    CPU[wall] = children_cpu() - c0  # the CLI's workers are waited for by it, so they count too
    if proc.returncode != 0:
        raise SystemExit(f"breakfast {' '.join(map(str, args))} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return wall, json.loads(proc.stdout)


def cores(wall: float) -> str:
    """How many cores a run actually got on average (on a shared machine, fewer than it asked for)."""
    return f"{CPU.get(wall, 0.0) / wall:.2f}" if wall > 0 else "-"


def setup_walls(doc) -> list[float]:
    return [d["wall_seconds"] for run in doc["runs"] for d in run["days"]]


def dask_costs(n_tasks: int = 200) -> dict:
    """LocalCluster start-up, and the round trip of an empty task through it (2 workers)."""
    from breakfast_cli.orchestration.blas import thread_settings
    from breakfast_cli.orchestration.dask_engine import DaskEngine
    from breakfast_cli.orchestration.tasks import Task

    t0 = time.monotonic()
    engine = DaskEngine("local", 2)
    startup = time.monotonic() - t0
    try:
        tasks = [Task("setup", 0, i, (), 0, None) for i in range(n_tasks)]
        engine.run(tasks[:4], thread_settings, lambda *a: None)  # warm: numpy imported in both workers
        t1 = time.monotonic()
        engine.run(tasks, thread_settings, lambda *a: None)
        per_task = (time.monotonic() - t1) / n_tasks
    finally:
        engine.close()
    return {"startup_s": startup, "empty_task_ms": 1000 * per_task}


def makespan(durations: list[float], cores: int) -> float:
    """Tasks handed to the first free core in submission order (what a Dask scheduler does)."""
    import heapq

    free = [0.0] * cores
    heapq.heapify(free)
    end = 0.0
    for d in durations:
        start = heapq.heappop(free)
        end = max(end, start + d)
        heapq.heappush(free, start + d)
    return end


def projection(walls: list[float], overhead: float, startup: float, seeds: int = 100, days: int = 15) -> list[str]:
    rng = random.Random(0)
    durations = [rng.choice(walls) + overhead for _ in range(seeds * days)]
    lines = [f"projection for {seeds} seeds x {days} days = {seeds * days} setups "
             f"(per-setup times resampled from the {len(walls)} measured, + {overhead:.2f} s overhead per task):"]
    for cores in (10, 100, 1000):
        span = makespan(durations, cores) + startup
        lines.append(f"  {cores:5d} cores: about {span / 60:6.1f} min  (lower bound {sum(durations) / cores / 60:6.1f} min; "
                     f"the longest setup alone {max(durations):.0f} s)")
    lines.append(f"  1 core: {sum(durations) / 3600:.1f} h")
    return lines


def previous_pool(previous: Path, seeds: list[int], days: int, workers: int) -> float:
    """The previous main's simulate-days --sim --workers N (one process per seed), its wall time."""
    env = checkout_env(previous)
    c0, t0 = children_cpu(), time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "breakfast_cli", "simulate-days", "--sim", "--days", str(days),
                           "--seeds", f"{seeds[0]}..{seeds[-1]}", "--workers", str(workers), "--json"],
                          capture_output=True, text=True, env=env, cwd=str(previous))
    if proc.returncode != 0:
        raise SystemExit(f"previous main failed:\n{proc.stderr[-2000:]}")
    wall = time.monotonic() - t0
    CPU[wall] = children_cpu() - c0
    return wall


def main() -> None:
    from breakfast_cli.cli_support import parse_seed_range

    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", default="0..7")
    ap.add_argument("--days", type=int, default=15)
    ap.add_argument("--speedup-seeds", default="0..1")
    ap.add_argument("--speedup-days", type=int, default=15)
    ap.add_argument("--previous", type=Path, help="a checkout of the previous main, for its per-seed pool")
    ap.add_argument("--skip-engines", action="store_true", help="only the speed-up figure")
    ap.add_argument("--skip-speedup", action="store_true", help="only the engines")
    args = ap.parse_args()
    seeds = parse_seed_range(args.seeds)
    base = ["simulate-days", "--sim", "--days", args.days, "--seeds", args.seeds]
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores", flush=True)

    sp = parse_seed_range(args.speedup_seeds)
    sbase = ["simulate-days", "--sim", "--days", args.speedup_days, "--seeds", args.speedup_seeds]
    if not args.skip_speedup:
        speedup(sp, sbase, args)
    if args.skip_engines:
        return
    engines(seeds, base, args)
    print(f"load average at end: {os.getloadavg()[0]:.1f}")


def speedup(sp, sbase, args) -> None:
    one, d1 = cli(*sbase)
    two, d2 = cli(*sbase, "--workers", 2)
    same = json.dumps(strip_wall(d1)) == json.dumps(strip_wall(d2))
    print(f"\nissue 9: {len(sp)} seeds x {args.speedup_days} days, side by side: 1 worker {one:.1f} s "
          f"({CPU[one]:.0f} CPU s, {cores(one)} cores used), 2 workers (per setup) {two:.1f} s ({CPU[two]:.0f} CPU s, "
          f"{cores(two)} cores used): x{one / two:.2f} (target 1.8); same JSON: {'yes' if same else 'NO'}; "
          f"median setup {statistics.median(setup_walls(d1)):.2f} s", flush=True)
    if args.previous:
        prev = previous_pool(args.previous, sp, args.speedup_days, 2)
        print(f"  previous main, 2 workers (one process per seed): {prev:.1f} s ({CPU[prev]:.0f} CPU s, "
              f"{cores(prev)} cores used), x{one / prev:.2f}", flush=True)


def engines(seeds, base, args) -> None:
    costs = dask_costs()
    print(f"\nDask: LocalCluster of 2 start-up {costs['startup_s']:.1f} s; an empty task's round trip "
          f"{costs['empty_task_ms']:.1f} ms (2 workers, 200 tasks)", flush=True)
    n = len(seeds) * args.days
    print(f"\n{len(seeds)} seeds x {args.days} days = {n} setup tasks, one run each:")
    print(f"  {'engine':40s} {'wall s':>8s} {'x 1 worker':>10s} {'cores used':>10s} {'outside setup, s/task':>22s}  same JSON?",
          flush=True)
    runs, ref = {}, None

    def report(name, wall, doc, workers):
        nonlocal ref
        runs[name] = (wall, doc)
        ref = ref or json.dumps(strip_wall(doc))
        outside = (wall * workers - sum(setup_walls(doc))) / n
        same = json.dumps(strip_wall(doc)) == ref
        one_wall = runs["1 local worker"][0]
        print(f"  {name:40s} {wall:8.1f} {one_wall / wall:10.2f} {cores(wall):>10s} {outside:22.2f}  {'yes' if same else 'NO'}",
              flush=True)

    report("1 local worker", *cli(*base), 1)
    report("local pool, 2 workers", *cli(*base, "--workers", 2), 2)
    report("Dask LocalCluster, 2 workers", *cli(*base, "--scheduler", "local", "--workers", 2), 2)
    with tempfile.TemporaryDirectory() as tmp:
        s1, s2 = Path(tmp) / "s1.json", Path(tmp) / "s2.json"
        w1, _ = cli(*base, "--shard", "1/2", "--out", s1)
        w2, _ = cli(*base, "--shard", "2/2", "--out", s2)
        wm, merged = cli("reproduce", "merge", s1, s2, "--out", Path(tmp) / "merged")
        CPU[w1 + w2 + wm] = CPU[w1] + CPU[w2] + CPU[wm]
        report("2 shards one after the other + merge", w1 + w2 + wm, merged, 1)
    print(f"  shards: {w1:.1f} s + {w2:.1f} s, merge {wm:.1f} s")
    walls = setup_walls(runs["1 local worker"][1])
    q = statistics.quantiles(walls, n=4) if len(walls) > 1 else [walls[0], walls[0], walls[0]]
    print(f"  per setup (1 worker): median {statistics.median(walls):.2f} s, quartiles {q[0]:.2f}-{q[2]:.2f} s, "
          f"max {max(walls):.1f} s")
    dask_wall, dask_doc = runs["Dask LocalCluster, 2 workers"]
    pool_wall, _ = runs["local pool, 2 workers"]
    print(f"  Dask against the local pool on the same {n} tasks: {dask_wall - pool_wall:+.1f} s wall "
          f"({(dask_wall - pool_wall) * 2 / n:+.2f} core-s per task)")
    outside = max(0.0, (dask_wall * 2 - sum(setup_walls(dask_doc))) / n)
    print()
    for line in projection(walls, outside, costs["startup_s"]):
        print(line)
    share = CPU[runs["1 local worker"][0]] / runs["1 local worker"][0]
    if share < 0.9:  # a shared machine: what the same setups take on a core of their own
        print(f"the same, each setup scaled to a core of its own (x {share:.2f}, the cores the 1-worker run got):")
        for line in projection([w * share for w in walls], outside * share, costs["startup_s"])[1:]:
            print(line)


if __name__ == "__main__":
    main()
