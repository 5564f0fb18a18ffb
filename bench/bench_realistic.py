"""Benchmark: what the realistic robot's self-knowledge costs, against the ideal robot, side by side.

    .venv/bin/python bench/bench_realistic.py [--setups 20] [--seeds 0..9] [--workers 2]
                                              [--parts beliefs,exp1,perception] [--json]

beliefs     20 seeded random setups of 4 graspable objects (tidy household), realistic and
            ideal robots on the same seeds: the realistic robot's localisation error (mean
            and p95 over setups of each setup's mean, and the worst) and believed-camera error,
            outcomes of both, and wall time per setup beside each other (same run).
exp1        Experiment 1 (`simulate-days --sim`) over the seeds for each robot x household,
            plus the realistic robot with --no-recovery: accuracy out of 15 and per-object
            PE/ME/GE beside the paper's Table II.
perception  the shipped detector's precision and recall on each household
            (`perception eval --household H`).

Nothing here is tuned to the paper: the parameters are the sensors' datasheets and the
literature's, and whatever error rates follow are printed as they are.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
BREAKFAST = [str(Path(sys.executable).parent / "breakfast")]


def p95(xs):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(0.95 * (len(xs) - 1))))] if xs else 0.0


def beliefs(n: int, seed0: int) -> dict:
    import numpy as np

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    graspable = [o.name for o in catalog.objects if o.graspable and o.name in scene.objects]
    out = {"realistic": [], "ideal": []}
    for k in range(n):
        seed = seed0 + k
        items = sorted(np.random.default_rng(10_000 + seed).choice(graspable, 4, replace=False).tolist())
        for robot in ("realistic", "ideal"):  # side by side: same seed, same items, same load
            r = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect, robot=robot)
            doc = r.to_json()
            out[robot].append({"seed": seed, "items": items, "correct": doc["correct"], "wall": r.wall_seconds,
                               "sim": r.sim_seconds, "robot": doc["robot"],
                               "errors": {e: sum(bool(o[e]) for o in doc["objects"]) for e in ("pe", "me", "ge")}})
            print(f"  {robot:9s} seed {seed:3d} {','.join(items):36s} correct={doc['correct']!s:5s} "
                  f"loc {100 * doc['robot']['localisation_error_m']['mean']:4.1f} cm  "
                  f"cam {1000 * doc['robot']['camera_error_m']:4.1f} mm  wall {r.wall_seconds:5.1f} s", flush=True)
    real = out["realistic"]
    summary = {
        "setups": n,
        "localisation_error_m": {"mean": statistics.mean(r["robot"]["localisation_error_m"]["mean"] for r in real),
                                 "p95": p95([r["robot"]["localisation_error_m"]["mean"] for r in real]),
                                 "max": max(r["robot"]["localisation_error_m"]["max"] for r in real)},
        "camera_error_m": {"mean": statistics.mean(r["robot"]["camera_error_m"] for r in real),
                           "p95": p95([r["robot"]["camera_error_m"] for r in real])},
    }
    for robot, rows in out.items():
        summary[robot] = {"correct": sum(r["correct"] for r in rows),
                          "wall_seconds_median": statistics.median(r["wall"] for r in rows),
                          "sim_seconds_median": statistics.median(r["sim"] for r in rows),
                          "errors": {e: sum(r["errors"][e] for r in rows) for e in ("pe", "me", "ge")}}
    return summary


def exp1(seeds: str, workers: int) -> list[dict]:
    configs = [("realistic", "tidy", True), ("ideal", "tidy", True), ("realistic", "cluttered", True),
               ("ideal", "cluttered", True), ("realistic", "tidy", False), ("realistic", "cluttered", False)]
    rows = []
    for robot, household, recovery in configs:
        t0 = time.monotonic()
        cmd = BREAKFAST + ["simulate-days", "--sim", "--days", "15", "--seeds", seeds, "--workers", str(workers),
                           "--robot", robot, "--household", household, "--json"]
        if not recovery:
            cmd.append("--no-recovery")
        doc = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        wall = time.monotonic() - t0
        rows.append({"robot": robot, "household": household, "recovery": recovery, "accuracy": doc["accuracy"],
                     "objects": doc["objects"], "timing": doc["timing"], "wall_seconds": round(wall, 1)})
        print(f"  {robot:9s} {household:9s} recovery={recovery!s:5s} correct per seed "
              f"{', '.join(doc['accuracy']['per_seed'])} (mean {doc['accuracy']['mean_correct']:.1f}/15)  "
              f"[{wall:.0f} s]", flush=True)
    return rows


def perception(images: int) -> list[dict]:
    rows = []
    for household in ("tidy", "cluttered"):
        cmd = BREAKFAST + ["perception", "eval", "--images", str(images), "--seed", "0", "--household", household,
                           "--json"]
        doc = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
        cls = doc["classes"]
        rows.append({"household": household, "min_precision": min(c["precision"] for c in cls.values()),
                     "min_recall": min(c["recall"] for c in cls.values()),
                     "mean_precision": statistics.mean(c["precision"] for c in cls.values()),
                     "mean_recall": statistics.mean(c["recall"] for c in cls.values()),
                     "position_error_m": doc["position_error_m"]})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", default="0..9")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--images", type=int, default=100)
    ap.add_argument("--parts", default="beliefs,exp1,perception")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    parts = set(args.parts.split(","))
    doc = {}
    if "beliefs" in parts:
        print(f"beliefs: {args.setups} setups of 4 graspable objects, realistic and ideal side by side")
        doc["beliefs"] = b = beliefs(args.setups, args.seed)
        loc, cam = b["localisation_error_m"], b["camera_error_m"]
        print(f"realistic robot: localisation error {100 * loc['mean']:.1f} cm mean, {100 * loc['p95']:.1f} cm p95 "
              f"(worst single check {100 * loc['max']:.1f} cm); camera {1000 * cam['mean']:.1f} mm mean, "
              f"{1000 * cam['p95']:.1f} mm p95")
        for robot in ("realistic", "ideal"):
            r = b[robot]
            print(f"{robot:9s}: {r['correct']}/{args.setups} correct, PE/ME/GE {r['errors']['pe']}/{r['errors']['me']}/"
                  f"{r['errors']['ge']}, median {r['wall_seconds_median']:.1f} wall s and "
                  f"{r['sim_seconds_median']:.0f} simulated s per setup")
    if "exp1" in parts:
        print(f"Experiment 1: seeds {args.seeds}, 15 days, {args.workers} workers")
        doc["exp1"] = exp1(args.seeds, args.workers)
        for r in doc["exp1"]:
            print(f"\n{r['robot']} robot, {r['household']} household, recovery {'on' if r['recovery'] else 'off'}: "
                  f"mean {r['accuracy']['mean_correct']:.1f}/15 correct (paper 10/15)")
            print(f"  {'object':8s} {'PE':>8s} {'ME':>8s} {'GE':>8s}   paper PE/ME/GE")
            for o in r["objects"]:
                p = o["paper"]
                print(f"  {o['object']:8s} {o['pe']:>8s} {o['me']:>8s} {o['ge']:>8s}   {p['pe']}, {p['me']}, {p['ge']}")
    if "perception" in parts:
        doc["perception"] = perception(args.images)
        for r in doc["perception"]:
            print(f"detector on the {r['household']} household: precision min {r['min_precision']:.3f} mean "
                  f"{r['mean_precision']:.3f}, recall min {r['min_recall']:.3f} mean {r['mean_recall']:.3f}, "
                  f"3D error median {100 * r['position_error_m']['median']:.2f} cm")
    if args.json:
        print(json.dumps(doc, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
