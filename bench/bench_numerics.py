"""Benchmark: the same seed gives the same JSON under every CPU this machine can emulate (issue 28).

    .venv/bin/python bench/bench_numerics.py [--seeds 0..19] [--robot realistic|ideal|both]
                                             [--tree DIR] [--native] [--json] [--save FILE]

For each emulated CPU (tests/test_numerics.py's list: OpenBLAS told to run another kernel, numpy
without AVX2 / AVX-512, libm without FMA, two BLAS threads) one child process runs every seed's
setup (a seeded random four of the graspable objects, as bench_speed) for each robot, started as
the `breakfast` executable starts (pinned libm included, where the checkout has it).  Printed: per
emulated CPU, how many setups gave byte-identical JSON (timings aside) to this CPU's own run, and
the median CPU seconds per setup.  `--tree DIR` measures another checkout (a git worktree of the
previous main: `git worktree add /tmp/before <commit>`), so before and after sit side by side.
`--native` adds a run with BREAKFAST_NUMERICS=native: the CPU cost of the pinned kernels.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _common import ROOT, checkout, checkout_env, random_four, seeds

sys.path.insert(0, str(ROOT / "tests"))


def worker(robot: str, seed_list: str) -> int:
    """Run each seed's setup; print one JSON line per setup: the JSON's digest and the CPU seconds."""
    try:
        from breakfast_cli.base.numerics import reexec_pinned
    except ImportError:  # a checkout from before the pins
        pass
    else:
        reexec_pinned()
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    for seed in seeds(seed_list):
        items = random_four(catalog, scene, seed)
        c0 = time.process_time()
        doc = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect, robot=robot).to_json()
        cpu = time.process_time() - c0
        doc.pop("wall_seconds"), doc.pop("timing")
        text = json.dumps(doc, sort_keys=True)
        print(json.dumps({"seed": seed, "robot": robot, "cpu": cpu, "correct": doc["correct"],
                          "digest": hashlib.sha256(text.encode()).hexdigest()}), flush=True)
    return 0


def run_series(tree: Path, extra: dict, robot: str, seed_list: str) -> list[dict]:
    from test_numerics import clean_env

    env = {**clean_env(**extra), "PYTHONPATH": checkout_env(tree)["PYTHONPATH"]}
    done = subprocess.run([sys.executable, __file__, "--worker", robot, seed_list], env=env, cwd=str(tree),
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"the worker ({extra}) failed:\n{done.stderr[-2000:]}")
    return [json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0..19")
    ap.add_argument("--robot", choices=("realistic", "ideal", "both"), default="both")
    ap.add_argument("--tree", default=None, help="the checkout to measure (default: this one)")
    ap.add_argument("--native", action="store_true", help="also run with BREAKFAST_NUMERICS=native")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--save", default=None)
    ap.add_argument("--worker", nargs=2, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(*args.worker)
    from test_numerics import emulated_cpus

    tree = checkout(args.tree or ROOT)
    robots = ("realistic", "ideal") if args.robot == "both" else (args.robot,)
    cpus = {"this CPU": {}, **emulated_cpus()}
    if args.native:
        cpus["this CPU, BREAKFAST_NUMERICS=native"] = {"BREAKFAST_NUMERICS": "native"}
    out = {"tree": str(tree), "seeds": args.seeds, "robots": list(robots), "cpus": {}}
    for robot in robots:
        reference = None
        for name, extra in cpus.items():
            rows = run_series(tree, extra, robot, args.seeds)
            if reference is None:
                reference = {r["seed"]: r["digest"] for r in rows}
            same = sum(reference[r["seed"]] == r["digest"] for r in rows)
            entry = out["cpus"].setdefault(name, {})
            entry[robot] = {"identical": same, "setups": len(rows), "correct": sum(r["correct"] for r in rows),
                            "median_cpu_s": round(statistics.median(r["cpu"] for r in rows), 2)}
            if not args.json:
                print(f"{robot:9s}  {name:40s}  identical {same:2d}/{len(rows):2d}  correct {entry[robot]['correct']:2d}"
                      f"  median CPU {entry[robot]['median_cpu_s']:.2f} s", flush=True)
    if args.json:
        print(json.dumps(out, indent=2))
    if args.save:
        Path(args.save).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONHASHSEED", "0")
    raise SystemExit(main())
