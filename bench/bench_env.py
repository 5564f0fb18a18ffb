"""Benchmark: BreakfastEnv's step throughput (steps/s, simulated seconds per wall second).

    .venv/bin/python bench/bench_env.py [--seeds N] [--random-steps N] [--camera qvga|vga] [--json]

Two agents on the tidy household: the planner agent on "milk-and-banana" (milk, cup,
banana; N seeds, recovery off), and RandomAgent (random meaningful actions, seeded) for a
fixed number of steps across episodes of at most 20 actions (random requests).  Per agent: env steps per
wall second, simulated seconds per wall second, the wall seconds per reset (the household
and robot built), and the share of step wall time spent rendering the observation's head
view.  For scale the same seeds run through run_setup (serve --sim's path) give the
executor's own simulated seconds per wall second.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

ITEMS = ["milk", "cup", "banana"]


class Timed:
    """Wraps the env's head-view render to count its wall time."""

    def __init__(self, env):
        self.seconds = 0.0
        inner = env._head_view

        def timed():
            t = time.perf_counter()
            try:
                return inner()
            finally:
                self.seconds += time.perf_counter() - t

        env._head_view = timed


def run_planner(env, seeds):
    from breakfast_cli.env import PlannerAgent

    steps = resets = 0
    wall_steps = wall_resets = sim = 0.0
    for seed in seeds:
        t = time.perf_counter()
        obs, info = env.reset(seed=seed, options={"breakfast": ITEMS})
        wall_resets += time.perf_counter() - t
        resets += 1
        agent = PlannerAgent(env)
        t = time.perf_counter()
        while True:
            obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
            steps += 1
            if terminated or truncated:
                break
        wall_steps += time.perf_counter() - t
        sim += info["outcome"]["sim_seconds"]
    return steps, resets, wall_steps, wall_resets, sim


def run_random(env, n_steps, seed):
    from breakfast_cli.env import RandomAgent

    steps = resets = 0
    wall_steps = wall_resets = sim = 0.0
    done = True
    while steps < n_steps:
        if done:
            t = time.perf_counter()
            obs, info = env.reset(seed=seed + resets)
            wall_resets += time.perf_counter() - t
            agent = RandomAgent(env, seed=seed + resets)
            resets += 1
        t = time.perf_counter()
        obs, _, terminated, truncated, info = env.step(agent.act(obs, info))
        wall_steps += time.perf_counter() - t
        steps += 1
        done = terminated or truncated
        if done:
            sim += info["outcome"]["sim_seconds"]
    if not done:
        sim += info["sim_time"]
    return steps, resets, wall_steps, wall_resets, sim


def figures(name, steps, resets, wall_steps, wall_resets, sim, render_s):
    return {"agent": name, "steps": steps, "episodes": resets,
            "steps_per_s": round(steps / wall_steps, 2),
            "sim_s_per_wall_s": round(sim / wall_steps, 2),
            "wall_s_per_step": round(wall_steps / steps, 3),
            "wall_s_per_reset": round(wall_resets / resets, 2),
            "head_view_share": round(render_s / wall_steps, 3)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--random-steps", type=int, default=40)
    ap.add_argument("--camera", default="qvga", choices=["qvga", "vga"])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from breakfast_cli.env import BreakfastEnv
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    rows = []
    for name in ("planner", "random"):
        env = BreakfastEnv(recovery=False, camera=args.camera, max_steps=20, catalog=catalog, scene=scene,
                           detect=detect)
        timer = Timed(env)
        if name == "planner":
            got = run_planner(env, range(args.seeds))
        else:
            got = run_random(env, args.random_steps, 100)
        env.close()
        rows.append(figures(name, *got, timer.seconds))
    walls, sims = [], []
    for seed in range(args.seeds):
        r = run_setup(ITEMS, seed=seed, catalog=catalog, scene=scene, detect=detect, recovery=False)
        walls.append(r.wall_seconds)
        sims.append(r.sim_seconds)
    setup = {"agent": "run_setup (serve --sim)", "runs": args.seeds,
             "sim_s_per_wall_s": round(sum(sims) / sum(walls), 2),
             "wall_s_per_setup": round(statistics.median(walls), 2)}
    doc = {"camera": args.camera, "env": rows, "setup": setup}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"BreakfastEnv, head view {args.camera}, tidy household, recovery off")
    print(f"{'agent':8} {'steps':>5} {'eps':>4} {'steps/s':>8} {'sim s/wall s':>12} {'wall s/step':>11} "
          f"{'wall s/reset':>12} {'head view':>9}")
    for r in rows:
        print(f"{r['agent']:8} {r['steps']:5d} {r['episodes']:4d} {r['steps_per_s']:8.2f} {r['sim_s_per_wall_s']:12.2f} "
              f"{r['wall_s_per_step']:11.3f} {r['wall_s_per_reset']:12.2f} {r['head_view_share'] * 100:8.1f}%")
    print(f"run_setup, same {args.seeds} seeds (the executor alone, world build included): "
          f"{setup['sim_s_per_wall_s']:.2f} sim s per wall s, median {setup['wall_s_per_setup']:.2f} s per setup")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
