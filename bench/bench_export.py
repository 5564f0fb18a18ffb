"""Dataset export speed: images/s of `breakfast perception export` (render, boxes, PNG writing),
per format and household, with the share of it spent rendering.

    .venv/bin/python bench/bench_export.py [--images 100] [--seed 0]

Writes into a temporary directory (removed) and prints one line per (household, format):
images/s, render seconds of the total, boxes per image and bytes written per image.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--images", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    import cv2

    cv2.setNumThreads(1)  # one core
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import household_scene_path
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.synthetic.export import export_dataset
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    print(f"perception export, {args.images} images each, seed {args.seed} (one core)")
    for household in ("tidy", "cluttered"):
        scene = load_scene(household_scene_path(household), catalog)
        protocol = "household" if household == "cluttered" else "arrangements"
        for fmt in ("yolo", "coco"):
            with tempfile.TemporaryDirectory() as tmp, open_world(scene, catalog, seed=args.seed, settle=0) as world:
                out = Path(tmp) / "ds"
                t0 = time.perf_counter()
                s = export_dataset(world, args.images, fmt, out, args.seed, protocol, household)
                wall = time.perf_counter() - t0
                size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
            print(f"  {household:9s} {fmt}: {args.images / wall:5.2f} images/s ({wall:.1f} s, of which render "
                  f"{s['render_seconds']:.1f} s); {s['boxes'] / args.images:.1f} boxes/image "
                  f"({s['truncated_boxes']} cut by the frame); {size / args.images / 1024:.0f} KiB/image")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
