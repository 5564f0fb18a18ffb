"""Profile one setup on the CPU clock, in both of its threads: the mind's and the hardware server's.

    .venv/bin/python bench/profile_setup.py [--seed 0] [--robot realistic|ideal] [--tree DIR]
                                            [--top 25] [--save PREFIX]

The setup is bench_speed.py's for that seed (a seeded random four of the graspable objects).
cProfile follows only the thread it is enabled in, so a second profiler runs inside the
hardware's server thread (physics, rendering, laser, odometry, sleep bookkeeping); both time
with time.thread_time, so other work on the machine does not count.  Printed: each thread's
total, the CPU inside pybullet.stepSimulation (the physics floor) and the setup's total over
it, and each thread's top functions by own time.  cProfile's overhead falls on Python calls,
so Python-heavy parts look dearer here than in bench_speed.py.  `--tree` profiles another
checkout (a git worktree of an earlier commit); `--save PREFIX` keeps PREFIX.mind and PREFIX.hw.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import threading
import time
from _common import ROOT, checkout, random_four


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robot", choices=("realistic", "ideal"), default="realistic")
    ap.add_argument("--tree", default=str(ROOT))
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--save", default=None)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(checkout(args.tree)))

    hardware_profiles = []
    run = threading.Thread.run

    def profiled_run(self):  # the hardware's server thread (breakfast_cli.port.channel) is "hardware"
        if self.name != "hardware":
            return run(self)
        prof = cProfile.Profile(time.thread_time)
        hardware_profiles.append(prof)
        prof.enable()
        try:
            run(self)
        finally:
            prof.disable()

    threading.Thread.run = profiled_run
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    items = random_four(catalog, scene, args.seed)
    mind = cProfile.Profile(time.thread_time)
    mind.enable()
    result = run_setup(items, seed=args.seed, catalog=catalog, scene=scene, detect=detect, robot=args.robot)
    mind.disable()
    stats = {"mind": pstats.Stats(mind), "hardware": pstats.Stats(hardware_profiles[0])}
    physics = sum(v[2] for k, v in stats["hardware"].stats.items() if k[2] == "<built-in method pybullet.stepSimulation>")
    total = sum(s.total_tt for s in stats.values())
    print(f"seed {args.seed} {args.robot} {','.join(items)}: {result.sim_seconds:.1f} simulated s, "
          f"{'correct' if result.correct else 'not correct'}")
    print(f"profiled CPU s: mind {stats['mind'].total_tt:.2f}, hardware {stats['hardware'].total_tt:.2f}, "
          f"physics (stepSimulation) {physics:.2f}; setup / physics {total / physics:.2f}x")
    for name, st in stats.items():
        print(f"\n== {name} thread")
        st.sort_stats("tottime").print_stats(args.top)
        if args.save:
            st.dump_stats(f"{args.save}.{'hw' if name == 'hardware' else name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
