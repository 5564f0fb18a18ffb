"""Perception figures: 200 held-out captures (odd seeds) of 3-8 catalog objects (tidy), or
of the cluttered household as it stands.

Prints per-class precision/recall, 3D position error (median, p95), distractors taken for
catalog objects and, for the same frames in the same run, the render time and the
detection+lifting time on one core.

    .venv/bin/python bench/bench_perception.py [--images 200] [--seed 0] [--household tidy|cluttered] [--mode vga|qvga]

--mode qvga renders the same captures at 320x240 (the camera's QVGA mode: the robot's coarse
scan views); an object counts as visible from a quarter of the 640x480 pixel threshold.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--household", choices=("tidy", "cluttered"), default="tidy")
    ap.add_argument("--mode", choices=("vga", "qvga"), default="vga")
    args = ap.parse_args()

    import cv2
    import numpy as np

    cv2.setNumThreads(1)  # one core
    from breakfast_cli.body.camera import CAMERA_MODES
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import household_scene_path
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.perception.detector import load_detector
    from breakfast_cli.synthetic.dataset import eval_seed, household_capture, make_capture
    from breakfast_cli.synthetic.train import evaluate
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    det = load_detector(None, catalog)
    scene = load_scene(household_scene_path(args.household), catalog)
    protocol = "household" if args.household == "cluttered" else "arrangements"
    render, detect = [], []
    t0 = time.perf_counter()
    intr = CAMERA_MODES[args.mode]
    with open_world(scene, catalog, seed=args.seed, settle=0) as world:
        report = evaluate(world, det, args.images, args.seed, protocol=protocol, intrinsics=intr)
        # timing pass over the first 50 frames: render and detect each, one after the other
        for i in range(min(50, args.images)):
            if protocol == "household":
                cap = household_capture(world, eval_seed(args.seed, i), labels=False, intrinsics=intr)
            else:
                cap = make_capture(world, eval_seed(args.seed, i), labels=False, intrinsics=intr)
            f = cap.frame
            a = time.perf_counter()
            det.detect(f.rgb, f.depth, f.intrinsics, f.pose)
            detect.append((time.perf_counter() - a) * 1000)
            render.append(f.render_ms)
    print(f"perception bench, {args.household} household ({protocol}): {args.images} held-out captures, seed {args.seed}, "
          f"{time.perf_counter() - t0:.0f} s total")
    print(f"{'object':15s} {'precision':>9s} {'recall':>7s} {'support':>7s}")
    worst_p, worst_r = 1.0, 1.0
    for name, row in report["classes"].items():
        flag = "" if row["precision"] >= 0.95 and row["recall"] >= 0.95 else "  < 0.95"
        worst_p, worst_r = min(worst_p, row["precision"]), min(worst_r, row["recall"])
        print(f"{name:15s} {row['precision']:9.3f} {row['recall']:7.3f} {row['support']:7d}{flag}")
    pe = report["position_error_m"]
    print(f"worst precision {worst_p:.3f}, worst recall {worst_r:.3f}")
    print(f"3D position error: median {pe['median'] * 100:.2f} cm, p95 {pe['p95'] * 100:.2f} cm")
    print(f"not scored: {report['not_scored']}")
    print(f"distractors: {report['distractors']}")
    print(f"one {intr.width}x{intr.height} frame, one core: render {np.median(render):.1f} ms (median), "
          f"detection+lifting {np.median(detect):.1f} ms (median), {np.percentile(detect, 95):.1f} ms (p95)")
    print(f"eval pass mean: detection+lifting {report['ms_per_frame']:.1f} ms, render {report['render_ms_per_frame']:.1f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
