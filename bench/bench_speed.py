"""Benchmark: one setup's speed beside a previous version of the code, on the same seeds.

    git worktree add /tmp/main-before <commit>          # the code to compare with (install nothing)
    .venv/bin/python bench/bench_speed.py --before /tmp/main-before [--runs 20] [--seed 0]
                                          [--robot realistic|ideal|both] [--json]

Two worker processes run setups with this interpreter, one importing the package from
`--before`, one from this checkout; setups are handed to them in turn (A then B on one seed,
B then A on the next), so the machine's load falls on both alike.  Each setup is a seeded
random four of the catalog's graspable objects (as bench_setup.py --random).  Printed for
each version: the median wall and CPU seconds per setup (CPU = the worker's process time
over the setup: trust it on a shared machine, where wall time also counts other people's
work), the real-time factor (simulated / wall seconds, and simulated / CPU seconds: the
factor on an idle core), the CPU seconds spent inside pybullet.stepSimulation (the physics
floor) and a setup's CPU over it, the setups correct and per-object PE / ME / GE counts.
`--after` (default: this checkout) is the code measured; without `--before` it runs twice
(a check that the two sides agree).  `--save FILE` keeps the JSON; `--log FILE` appends each
setup's row to FILE as it finishes (one JSON line), so a run stopped part-way keeps what it
measured; `--report FILE` prints the tables of a saved JSON, or of one or more logs.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _common import ROOT, checkout, checkout_env, random_four


def _count_physics() -> dict:
    """Wrap pybullet.stepSimulation to add up the CPU seconds its calls take (the physics floor:
    what a setup cannot cost less than).  The wrapper's own cost is two clock reads a step."""
    import pybullet

    spent = {"cpu": 0.0, "steps": 0}
    step, clock = pybullet.stepSimulation, time.thread_time

    def counted(*args, **kwargs):
        t0 = clock()
        try:
            return step(*args, **kwargs)
        finally:
            spent["cpu"] += clock() - t0
            spent["steps"] += 1

    pybullet.stepSimulation = counted
    return spent


def worker(tree: str) -> int:
    """Read {"seed", "robot"} lines, run each setup, answer with one JSON line."""
    sys.path.insert(0, tree)
    try:  # started as the `breakfast` executable starts: numerics pinned, libm's too (base/numerics.py)
        from breakfast_cli.base.numerics import reexec_pinned
    except ImportError:  # a checkout from before the pins
        pass
    else:
        reexec_pinned()
    physics = _count_physics()
    import breakfast_cli
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    src = str(Path(breakfast_cli.__file__).resolve().parent.parent)
    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    print(json.dumps({"ready": src}), flush=True)
    for line in sys.stdin:
        job = json.loads(line)
        items = random_four(catalog, scene, job["seed"])
        p0, n0 = physics["cpu"], physics["steps"]
        c0, w0 = time.process_time(), time.monotonic()
        r = run_setup(items, seed=job["seed"], catalog=catalog, scene=scene, detect=detect, robot=job["robot"])
        cpu, wall = time.process_time() - c0, time.monotonic() - w0
        print(json.dumps({"seed": job["seed"], "robot": job["robot"], "items": items, "cpu": cpu, "wall": wall,
                          "physics_cpu": physics["cpu"] - p0, "physics_steps": physics["steps"] - n0,
                          "result": r.to_json()}), flush=True)
    return 0


class Worker:
    def __init__(self, tree: Path):
        self.proc = subprocess.Popen([sys.executable, __file__, "--worker", str(tree)], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, text=True, env=checkout_env(tree), cwd=str(tree))
        hello = json.loads(self.proc.stdout.readline())
        self.src = hello["ready"]
        if Path(self.src).resolve() != tree.resolve():
            raise SystemExit(f"the worker for {tree} imported breakfast_cli from {self.src}")

    def run(self, seed: int, robot: str) -> dict:
        self.proc.stdin.write(json.dumps({"seed": seed, "robot": robot}) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit(f"the worker for {self.src} died")
        return json.loads(line)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait(timeout=60)


def summarise(rows: list[dict]) -> dict:
    per_object: dict[str, dict] = {}
    for r in rows:
        for o in r["result"]["objects"]:
            c = per_object.setdefault(o["item"], {"n": 0, "pe": 0, "me": 0, "ge": 0})
            c["n"] += 1
            for k in ("pe", "me", "ge"):
                c[k] += int(o[k])
    sims = [r["result"]["sim_seconds"] for r in rows]
    return {
        "runs": len(rows),
        "correct": sum(r["result"]["correct"] for r in rows),
        "wall_seconds_median": statistics.median(r["wall"] for r in rows),
        "cpu_seconds_median": statistics.median(r["cpu"] for r in rows),
        "sim_seconds_median": statistics.median(sims),
        "rtf_wall_median": statistics.median(r["result"]["sim_seconds"] / r["wall"] for r in rows),
        "rtf_cpu_median": statistics.median(r["result"]["sim_seconds"] / r["cpu"] for r in rows),
        "physics_cpu_median": statistics.median(r.get("physics_cpu", float("nan")) for r in rows),
        "physics_steps_median": statistics.median(r.get("physics_steps", 0) for r in rows),
        # a setup's CPU over its physics stepping's: 1.0 would be the physics alone
        "cpu_over_physics_median": statistics.median(r["cpu"] / r["physics_cpu"] if r.get("physics_cpu") else
                                                     float("nan") for r in rows),
        "errors": {k: sum(c[k] for c in per_object.values()) for k in ("pe", "me", "ge")},
        "per_object": per_object,
        "outcomes_equal": None,
        "json_identical": None,
    }


def _json_minus_wall(r: dict) -> str:
    doc = dict(r["result"])
    doc.pop("wall_seconds", None)
    doc.pop("timing", None)  # wall and CPU seconds
    return json.dumps(doc, sort_keys=True)


def _outcome(r: dict) -> list:
    return [r["result"]["correct"]] + [(o["item"], o["pe"], o["me"], o["ge"]) for o in r["result"]["objects"]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=None, help="a checkout (git worktree) of the code to compare with")
    ap.add_argument("--after", default=None, help="the checkout to measure (default: this one)")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robot", choices=("realistic", "ideal", "both"), default="both")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--save", default=None, help="also write the JSON (with every run) to this file")
    ap.add_argument("--log", default=None, help="append each setup's row to this file as it finishes (JSON lines)")
    ap.add_argument("--report", default=None, nargs="+",
                    help="print the tables of a JSON saved before, or of --log files, run nothing")
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        return worker(args.worker)
    if args.report:
        report(_saved(args.report))
        return 0
    after = checkout(args.after) if args.after else ROOT
    before = checkout(args.before) if args.before else after
    robots = ("realistic", "ideal") if args.robot == "both" else (args.robot,)
    sides = {"before": Worker(before), "after": Worker(after)}
    rows: dict[tuple, list] = {(s, k): [] for s in sides for k in robots}
    try:
        for i in range(args.runs):
            seed = args.seed + i
            for j, robot in enumerate(robots):
                order = ("before", "after") if (i + j) % 2 == 0 else ("after", "before")
                for side in order:
                    rows[(side, robot)].append(sides[side].run(seed, robot))
                    if args.log:
                        with open(args.log, "a") as log:
                            log.write(json.dumps({"side": side, "tree": str(before if side == "before" else after),
                                                  **rows[(side, robot)][-1]}) + "\n")
                if not args.json:
                    b, a = rows[("before", robot)][-1], rows[("after", robot)][-1]
                    same = ("identical" if _json_minus_wall(b) == _json_minus_wall(a) else
                            "same" if _outcome(b) == _outcome(a) else "DIFFERENT")
                    print(f"seed {seed:3d} {robot:9s} {','.join(a['items']):30s} before: cpu {b['cpu']:5.2f} s "
                          f"wall {b['wall']:5.2f} s {'ok ' if b['result']['correct'] else 'BAD'}  after: cpu "
                          f"{a['cpu']:5.2f} s wall {a['wall']:5.2f} s {'ok ' if a['result']['correct'] else 'BAD'}"
                          f"  sim {b['result']['sim_seconds']:.1f}/{a['result']['sim_seconds']:.1f} s  "
                          f"outcome {same}", flush=True)
    finally:
        for w in sides.values():
            w.close()
    out = tables(rows, before, after, robots)
    if args.save:
        Path(args.save).write_text(json.dumps(out, indent=1))
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        report(out)
    return 0


def _saved(paths: list[str]) -> dict:
    """The run of a saved JSON, or the rows of --log files put together (pairs of one seed)."""
    if len(paths) == 1 and not paths[0].endswith(".jsonl"):
        return json.loads(Path(paths[0]).read_text())
    found: dict[tuple, dict] = {}
    trees = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            r = json.loads(line)
            found[(r["side"], r["robot"], r["seed"])] = r
            trees[r["side"]] = r["tree"]
    robots = sorted({k[1] for k in found})
    rows = {(side, robot): [] for side in ("before", "after") for robot in robots}
    for side, robot, seed in sorted(found, key=lambda k: k[2]):
        if (("before" if side == "after" else "after"), robot, seed) in found:  # only whole pairs
            rows[(side, robot)].append(found[(side, robot, seed)])
    return tables(rows, trees.get("before"), trees.get("after"), robots)


def tables(rows: dict, before, after, robots) -> dict:
    """bench_speed's JSON: each robot's summary on both sides, and every run."""
    out = {"before": str(before), "after": str(after), "robots": {}}
    for robot in robots:
        s = {side: summarise(rows[(side, robot)]) for side in ("before", "after")}
        pairs = list(zip(rows[("before", robot)], rows[("after", robot)]))
        same = sum(_outcome(b) == _outcome(a) for b, a in pairs)
        identical = sum(_json_minus_wall(b) == _json_minus_wall(a) for b, a in pairs)
        for side in ("before", "after"):
            s[side]["outcomes_equal"] = same
            s[side]["json_identical"] = identical
        out["robots"][robot] = s
    out["runs"] = {f"{side}/{robot}": v for (side, robot), v in rows.items()}
    return out


def report(out: dict) -> None:
    """The before/after table of each robot, from bench_speed's JSON."""
    for robot, s in out["robots"].items():
        b, a = s["before"], s["after"]
        print(f"\n{robot} robot, {b['runs']} setups (before: {out['before']}; after: {out['after']})")
        print(f"  {'':28s} {'before':>10s} {'after':>10s} {'speed-up':>8s}")
        for key, label, fmt in (("wall_seconds_median", "wall s per setup (median)", "{:10.2f}"),
                                ("cpu_seconds_median", "CPU s per setup (median)", "{:10.2f}"),
                                ("sim_seconds_median", "simulated s (median)", "{:10.1f}"),
                                ("rtf_wall_median", "real-time factor, wall", "{:9.1f}x"),
                                ("rtf_cpu_median", "real-time factor, CPU", "{:9.1f}x"),
                                ("physics_cpu_median", "physics CPU s (median)", "{:10.2f}"),
                                ("physics_steps_median", "stepSimulation calls", "{:10.0f}"),
                                ("cpu_over_physics_median", "setup CPU / physics CPU", "{:9.2f}x")):
            if key not in b or key not in a:
                continue
            num, den = (a[key], b[key]) if key.startswith("rtf") else (b[key], a[key])
            ratio = num / den if den else float("nan")
            print(f"  {label:28s} {fmt.format(b[key])} {fmt.format(a[key])} {ratio:7.2f}x")
        print(f"  {'setups correct':28s} {b['correct']:>7d}/{b['runs']} {a['correct']:>7d}/{a['runs']}")
        print(f"  {'PE / ME / GE (all objects)':28s} {'%d/%d/%d' % tuple(b['errors'].values()):>10s} "
              f"{'%d/%d/%d' % tuple(a['errors'].values()):>10s}")
        print(f"  setups with the same outcome on both sides: {b['outcomes_equal']}/{b['runs']}; with byte-identical "
              f"JSON (wall times aside): {b['json_identical']}/{b['runs']}")
        for name in sorted(set(b["per_object"]) | set(a["per_object"])):
            cb = b["per_object"].get(name, {"n": 0, "pe": 0, "me": 0, "ge": 0})
            ca = a["per_object"].get(name, {"n": 0, "pe": 0, "me": 0, "ge": 0})
            print(f"    {name:14s} n={cb['n']:2d}  PE {cb['pe']}/{ca['pe']}  ME {cb['me']}/{ca['me']}  "
                  f"GE {cb['ge']}/{ca['ge']}   (before/after)")
        for side in ("before", "after"):
            for r in out.get("runs", {}).get(f"{side}/{robot}", []):
                for o in r["result"]["objects"]:
                    if o["pe"] or o["me"] or o["ge"]:
                        print(f"  {side}: seed {r['seed']} {o['item']} {'PE ' if o['pe'] else ''}"
                              f"{'ME ' if o['me'] else ''}{'GE ' if o['ge'] else ''}({o['note'] or 'no note'})")

if __name__ == "__main__":
    raise SystemExit(main())
