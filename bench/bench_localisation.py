"""Benchmark: localisation along the routes of breakfast setups, odometry alone against the filter.

    .venv/bin/python bench/bench_localisation.py [--seeds N] [--seed S] [--json]

For each seed the household is built (seeded), the Fetch-like robot drives the base route of
a four-object setup (each object's kitchen table, staging and docking at it, then its dining
slot, with a pause while docked) with the Navigator steering by the robot's own estimate (wheel odometry
with seeded slip and this robot's systematic errors, laser scans with seeded noise, Monte
Carlo localisation); dead reckoning on the same odometry is computed beside it.  Printed over all seeds: the position error of
odometry alone and of the localiser's belief at every laser tick (mean, p95, max), the same at
rest after each move (where the robot looks and places), the heading errors, and the cost:
scans per simulated second and CPU seconds per route beside the ideal robot's on the same
route (process time, so other work on the machine does not inflate it), the CPU seconds of the
filter's own updates (prediction, correction, resampling: the thread's clock around each
scan's update), its particles per update and the tempering search's evaluations per scan.
`--tree DIR` measures another checkout (a git worktree of an earlier commit) with this script;
`--site DIR` hands the mind that site (its map and marked tables) instead of the floor-plan survey.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from _common import BREAKFASTS, use_checkout

TREE = use_checkout()



def _stats(values) -> dict:
    import numpy as np

    v = np.asarray(values, float)
    return {"mean": float(v.mean()), "p95": float(np.percentile(v, 95)), "max": float(v.max())}


def run_one(seed: int, items, site_dir=None):
    from breakfast_cli.robot.estimator import OdometryLocaliser
    from breakfast_cli.robot.navigation import Navigator
    from breakfast_cli.robot.routes import drive_route, setup_route
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    samples, stops = [], []

    def err(a, b):
        return math.hypot(a[0] - b[0], a[1] - b[1]), abs((a[2] - b[2] + math.pi) % (2 * math.pi) - math.pi)

    site = None
    if site_dir is not None:  # the mind on this site's map (a shipped site: the robot's own mapping run)
        from breakfast_cli.house.site import load_site

        site = load_site(Path(site_dir))
    with open_world(seed=seed, settle=0.0) as w, robot_in(w, "realistic", seed, **({"site": site} if site else {})) \
            as (body, hw, _, robot):
        robot.set_time_step(1 / 120)  # the executor's physics step
        dead = OdometryLocaliser(w.scene.robot_start)  # dead reckoning on the same odometry, for comparison
        step = robot.step

        def watched(*a, **k):  # the bench (not the robot) compares belief and truth after every tick
            step(*a, **k)
            dead.on_motion(hw)
            truth = body.true_base_pose()
            e, ea = err(robot.base_pose(), truth)
            o, oa = err(dead.pose(), truth)
            samples.append((robot.sim_time, e, ea, o, oa))

        def stop(kind):
            truth = body.true_base_pose()
            stops.append((kind, err(robot.base_pose(), truth)[0], err(dead.pose(), truth)[0]))

        robot.step = watched
        pf = robot.localiser._loc.pf  # the bench times the filter's updates and counts its particles
        on_scan, filter_cpu, particles = robot.localiser._loc.on_scan, [0.0], []

        def timed_scan(ranges):
            c0 = time.thread_time()
            on_scan(ranges)
            filter_cpu[0] += time.thread_time() - c0
            particles.append(len(pf.particles))

        robot.localiser._loc.on_scan = timed_scan
        t0 = time.process_time()
        robot.step(0.5)
        results = drive_route(robot, Navigator(w.scene), setup_route(w.scene, items), on_stop=stop)
        cpu = time.process_time() - t0
        metres, sim_s, scans = hw._odometry.distance, robot.sim_time, robot.localiser.scans
        ess_evaluations = getattr(pf, "ess_evaluations", None)
    with open_world(seed=seed, settle=0.0) as w, robot_in(w, "ideal", seed) as (_, _, _, robot):
        robot.set_time_step(1 / 120)  # the same route by the ideal robot: the baseline cost
        t0 = time.process_time()
        robot.step(0.5)
        drive_route(robot, Navigator(w.scene), setup_route(w.scene, items))
        cpu_bare = time.process_time() - t0
    return {"seed": seed, "items": list(items), "ok": all(r.ok for r in results if r is not None),
            "metres": metres, "sim_seconds": sim_s, "cpu_seconds": cpu, "cpu_seconds_bare": cpu_bare,
            "samples": samples, "stops": stops, "scans": scans, "filter_cpu_seconds": filter_cpu[0],
            "particles_mean": float(sum(particles) / max(len(particles), 1)), "ess_evaluations": ess_evaluations}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10, help="how many seeds (setups)")
    ap.add_argument("--seed", type=int, default=0, help="the first seed")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--tree", default=None, help="measure this checkout instead of the bench's own")
    ap.add_argument("--site", default=None, help="the mind's site directory (default: the household's floor-plan "
                    "survey), e.g. sim_scenes/sites/tidy")
    args = ap.parse_args(argv)
    if args.seeds < 1:
        print("error: --seeds must be at least 1", file=sys.stderr)
        return 2

    import numpy as np

    runs = [run_one(args.seed + k, BREAKFASTS[k % len(BREAKFASTS)], args.site) for k in range(args.seeds)]
    samples = [s for r in runs for s in r["samples"]]
    stops = [s for r in runs for s in r["stops"]]
    sim_s = sum(r["sim_seconds"] for r in runs)
    out = {
        "seeds": args.seeds, "first_seed": args.seed, "all_routes_driven": all(r["ok"] for r in runs),
        "metres": sum(r["metres"] for r in runs), "sim_seconds": sim_s,
        "odometry_m": _stats([s[3] for s in samples]), "filter_m": _stats([s[1] for s in samples]),
        "odometry_at_rest_m": _stats([s[2] for s in stops]), "filter_at_rest_m": _stats([s[1] for s in stops]),
        "odometry_yaw_deg": _stats([math.degrees(s[4]) for s in samples]),
        "filter_yaw_deg": _stats([math.degrees(s[2]) for s in samples]),
        "scans_per_sim_second": sum(r["scans"] for r in runs) / sim_s,
        "cpu_seconds_per_route": float(np.median([r["cpu_seconds"] for r in runs])),
        "cpu_seconds_per_route_without": float(np.median([r["cpu_seconds_bare"] for r in runs])),
        "filter_cpu_seconds_per_route": float(np.median([r["filter_cpu_seconds"] for r in runs])),
        "particles_per_update": float(np.mean([r["particles_mean"] for r in runs])),
        "tempering_evaluations_per_scan": (None if any(r["ess_evaluations"] is None for r in runs) else
                                           sum(r["ess_evaluations"] for r in runs) / sum(r["scans"] for r in runs)),
        "tree": str(TREE), "site": args.site,
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"{args.seeds} setup routes (seeds {args.seed}..{args.seed + args.seeds - 1}) driven by the realistic robot "
          f"on its own estimate, {out['metres']:.0f} m in {sim_s:.0f} simulated s; "
          f"every route driven: {out['all_routes_driven']}")
    print(f"{'position error (cm)':28s} {'mean':>7s} {'p95':>7s} {'max':>7s}")
    for label, key, scale in (("odometry alone, every tick", "odometry_m", 100), ("localiser, every tick", "filter_m", 100),
                              ("odometry alone, at rest", "odometry_at_rest_m", 100),
                              ("localiser, at rest", "filter_at_rest_m", 100),
                              ("odometry heading (deg)", "odometry_yaw_deg", 1),
                              ("localiser heading (deg)", "filter_yaw_deg", 1)):
        st = out[key]
        print(f"{label:28s} {st['mean'] * scale:7.2f} {st['p95'] * scale:7.2f} {st['max'] * scale:7.2f}")
    print(f"{out['scans_per_sim_second']:.1f} scans per simulated second; CPU s per route (physics included) "
          f"{out['cpu_seconds_per_route']:.1f} for the realistic robot, {out['cpu_seconds_per_route_without']:.1f} "
          f"for the ideal one on the same route")
    evals = out["tempering_evaluations_per_scan"]
    print(f"the filter's updates: {out['filter_cpu_seconds_per_route']:.2f} CPU s per route (median), "
          f"{out['particles_per_update']:.0f} particles per update (mean)"
          + ("" if evals is None else f", {evals:.1f} tempering evaluations per scan") + f"  [{out['tree']}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
