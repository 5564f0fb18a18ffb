"""Benchmark: what the world's driver process costs a setup, on the same code and seeds.

    .venv/bin/python bench/bench_apart.py [--seeds 0..2] [--household tidy|cluttered]

Each seed's setup (a seeded random four of the graspable objects, as bench_speed.py) runs twice
in this process: with the world in its driver process (run_setup's default) and with both sides
in one process (an observer that attaches to the world keeps them together), which give the
same outcome (tests/test_mind_apart.py); one setup of each, not counted, warms up first.  Printed
per mode: the CPU seconds per setup as the
operating system counts them (this process's own, plus the driver child's, from getrusage),
and for the apart runs the split the outcome's timing reports (mind, world, the port's share)
and the round trips.  Run in a process of its own (the numerics are pinned when it starts).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import sys
import time

from _common import ROOT, random_four, seeds

sys.path.insert(0, str(ROOT))


class _InProcess:
    """An observer that attaches to the world: run_setup keeps both sides in this process."""

    def attach(self, world, body):
        pass


def _cpu() -> float:
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def main(argv=None) -> int:
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import households
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0..2")
    ap.add_argument("--household", default="tidy")
    args = ap.parse_args(argv)
    catalog = load_catalog()
    scene = load_scene(households()[args.household], catalog=catalog)
    detect = default_detector(catalog)
    rows = {"apart": [], "one process": []}
    warm = random_four(catalog, scene, 99)  # first-use costs (imports, the mind's model) belong to neither
    run_setup(warm, seed=99, catalog=catalog, scene=scene, detect=detect)
    run_setup(warm, seed=99, catalog=catalog, scene=scene, detect=detect, observers=[_InProcess()])
    for seed in seeds(args.seeds):
        items = random_four(catalog, scene, seed)
        for mode in ("apart", "one process"):  # same order each seed; the outcome is the same
            observers = [] if mode == "apart" else [_InProcess()]
            c0, w0 = _cpu(), time.monotonic()
            r = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect, observers=observers)
            rows[mode].append({"cpu": _cpu() - c0, "wall": time.monotonic() - w0, "timing": r.to_json()["timing"],
                               "correct": r.correct})
            print(f"seed {seed} {mode:12s} {rows[mode][-1]['cpu']:6.2f} CPU s  {rows[mode][-1]['wall']:6.1f} wall s"
                  f"  correct {r.correct}", flush=True)
    med = {m: statistics.median(x["cpu"] for x in v) for m, v in rows.items()}
    a = rows["apart"]
    print(f"median CPU per setup: apart {med['apart']:.2f} s, one process {med['one process']:.2f} s "
          f"({100 * (med['apart'] / med['one process'] - 1):+.1f}%)")
    print(f"apart, as the outcome reports it: mind {statistics.median(x['timing']['mind_cpu_seconds'] for x in a):.2f}"
          f" s + world {statistics.median(x['timing']['world_cpu_seconds'] for x in a):.2f} s; the port "
          f"{statistics.median(x['timing']['port_cpu_seconds'] for x in a):.2f} s over "
          f"{statistics.median(x['timing']['round_trips'] for x in a):.0f} round trips")
    return 0


if __name__ == "__main__":
    sys.exit(main())
