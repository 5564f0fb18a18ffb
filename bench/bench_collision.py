"""Benchmark: the arm's collision check, one query per body against one per link (the old way).

    .venv/bin/python bench/bench_collision.py [--poses 3000]

The robot's own model is docked at kitchen-1 and at the dining table with the scene's objects
there as perceived proxies; the same random arm poses (and a held mug's proxy, half of them)
go through both checks.  Prints how many decisions agree and the CPU microseconds per check.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=3000)
    args = ap.parse_args(argv)

    import numpy as np

    from breakfast_cli.body.spec import ARM_JOINTS
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.robot.grasp_plan import plan_grasp
    from breakfast_cli.robot.grasping import arm_collision_fn, held_proxy
    from test_collision_batch import docked_model, per_link_collision_fn

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    for table in ("kitchen-1", "dining"):
        model, robot, ps, work = docked_model(scene, catalog, table)
        mug = catalog.get("mug")
        held = held_proxy(ps, mug, plan_grasp(mug, (work[0] + 0.6, work[1], 0.8), None, 0.75, work[2]))
        lows = np.array([model.limits[n][0] for n in ARM_JOINTS])
        highs = np.array([model.limits[n][1] for n in ARM_JOINTS])
        poses = [tuple(q) for q in np.random.default_rng(3).uniform(lows, highs, (args.poses, 7))]
        for label, h in (("empty hand", None), ("holding a mug", held)):
            fns = {"per link": per_link_collision_fn(robot, ps, held=h), "per body": arm_collision_fn(robot, ps, held=h)}
            answers, cpu = {}, {}
            for name, fn in fns.items():
                c0 = time.process_time()
                answers[name] = [fn(q) for q in poses]
                cpu[name] = (time.process_time() - c0) / len(poses) * 1e6
            agree = sum(a == b for a, b in zip(answers["per link"], answers["per body"]))
            print(f"{table:10s} {label:14s} {len(poses)} poses, {np.mean(answers['per body']) * 100:4.1f}% colliding: "
                  f"{agree}/{len(poses)} decisions agree; per link {cpu['per link']:6.0f} us, per body "
                  f"{cpu['per body']:6.0f} us per check ({cpu['per link'] / cpu['per body']:.2f}x)")
        model.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
