"""Benchmark: the robot in clutter, Experiment 1 per robot x household, and what its
obstacle map and extra views cost.

    .venv/bin/python bench/bench_clutter.py [--seeds 0..9] [--workers 2]
        [--configs realistic:cluttered,realistic:tidy,ideal:cluttered,ideal:tidy] [--no-recovery]
        [--code DIR]            # run another checkout's code (a git worktree of an older main)
        [--from-json FILE ...]  # summarise saved `simulate-days --sim --json` documents instead
        [--cost N]              # also N cluttered setups in-process: CPU of the map and views
        [--layouts N]           # also N setups on cluttered layouts never seen (world/layouts.py)
        [--json]

Per configuration it prints: correct setups out of 15 per seed and their mean, PE / ME / GE
per object, contacts per setup (distractors and other objects touched, knocked over, moved
more than 2 cm: breakfast_cli.world.contacts), simulated seconds per setup (median), the
look-alike confusion (picks that used a look-alike's place: "mistaken_for"), views per
object, and the CPU and wall seconds of the whole run (this process's children).

--layouts draws N households with world/layouts.py (seeds 1000 + i: Table I's objects, their
look-alikes and 8 distractors over the kitchen tables) and sets one of Table I's breakfasts
in each, in this process (with --code, run this script under that checkout's PYTHONPATH).

--cost runs Table I's breakfasts on the cluttered household in this process, timing
(CPU seconds of this thread) the obstacle map's updates and the base views' driving and
looking, per setup.  Nothing here is tuned to a seed or to the paper.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from _common import run_breakfast_json

ROOT = Path(__file__).resolve().parent.parent
if not os.environ.get("PYTHONPATH"):  # PYTHONPATH=OTHER_CHECKOUT runs that code in-process
    sys.path.insert(0, str(ROOT))

CONTACT_KEYS = ("distractors", "other_objects", "knocked_over", "moved")
DEFAULT_CONFIGS = "realistic:cluttered,realistic:tidy,ideal:cluttered,ideal:tidy"


def run_config(robot: str, household: str, seeds: str, workers: int, recovery: bool, code: Path | None) -> dict:
    """simulate-days --sim --json in a subprocess; returns its document plus CPU and wall seconds."""
    args = ["simulate-days", "--sim", "--days", "15", "--seeds", seeds, "--workers", str(workers),
            "--robot", robot, "--household", household, "--json"] + ([] if recovery else ["--no-recovery"])
    return run_breakfast_json(args, code, f"simulate-days for {robot}/{household}")


def summarise(doc: dict) -> dict:
    runs = doc["runs"]
    days = [d for r in runs for d in r["days"]]
    per_seed = [sum(bool(d["correct"]) for d in r["days"]) for r in runs]
    objects: dict[str, dict] = {}
    mistaken: dict[str, int] = {}
    views = []
    for d in days:
        for o in d["objects"]:
            if o.get("user_fetch"):
                continue
            row = objects.setdefault(o["item"], {"n": 0, "pe": 0, "me": 0, "ge": 0})
            row["n"] += 1
            for e in ("pe", "me", "ge"):
                row[e] += bool(o[e])
            if o.get("mistaken_for"):
                key = f"{o['item']}->{o['mistaken_for']}"
                mistaken[key] = mistaken.get(key, 0) + 1
            if "views" in o:
                views.append(o["views"])
    contacts = {k: sum((d.get("contacts") or {}).get(k, 0) for d in days) / max(1, len(days)) for k in CONTACT_KEYS}
    has_contacts = any("contacts" in d for d in days)
    return {
        "robot": doc.get("robot"), "household": doc.get("household"), "recovery": doc.get("recovery"),
        "seeds": [r["seed"] for r in runs], "correct_per_seed": per_seed,
        "mean_correct": statistics.mean(per_seed) if per_seed else 0.0, "setups": len(days),
        "objects": objects, "contacts_per_setup": contacts if has_contacts else None,
        "sim_seconds_per_setup": statistics.median(d["sim_seconds"] for d in days) if days else 0.0,
        "mistaken_for": mistaken, "views_per_object": statistics.mean(views) if views else None,
        "cpu_seconds": doc.get("_cpu_s"), "wall_seconds": doc.get("_wall_s"),
    }


def print_summary(s: dict, label: str) -> None:
    print(f"\n== {label}: {s['robot']} robot, {s['household']} household, recovery {s['recovery']}, "
          f"seeds {s['seeds'][0]}..{s['seeds'][-1]} ({s['setups']} setups)")
    print(f"correct per seed: {s['correct_per_seed']}  mean {s['mean_correct']:.1f}/15")
    for name, row in s["objects"].items():
        print(f"  {name:14s} PE {row['pe']:3d}  ME {row['me']:3d}  GE {row['ge']:3d}  of {row['n']}")
    if s["contacts_per_setup"] is not None:
        c = s["contacts_per_setup"]
        print("contacts per setup: " + ", ".join(f"{k} {c[k]:.2f}" for k in CONTACT_KEYS))
    print(f"sim seconds per setup (median): {s['sim_seconds_per_setup']:.1f}")
    print(f"look-alike confusion (picks at a look-alike's place): {s['mistaken_for'] or 'none'}")
    if s["views_per_object"] is not None:
        print(f"views per grasped object (mean): {s['views_per_object']:.1f}")
    if s["cpu_seconds"] is not None:
        print(f"run: {s['cpu_seconds']:.0f} CPU s, {s['wall_seconds']:.0f} wall s "
              f"({s['cpu_seconds'] / max(1, s['setups']):.1f} CPU s per setup)")


def cost(n: int) -> dict:
    """CPU seconds per setup of the obstacle map's updates and of the base views, in-process."""
    from breakfast_cli.experiments.sim_days import day_seed
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import household_scene_path
    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.memory.episodic import load_preset
    from breakfast_cli.robot import executor as ex_mod
    from breakfast_cli.robot import occupancy
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(household_scene_path("cluttered"), catalog)
    detect = default_detector(catalog)
    spent = {"map": 0.0, "views": 0.0}
    integrate, elsewhere = occupancy.ObstacleMap.integrate, ex_mod.Executor._look_from_elsewhere

    def timed(key, fn):
        def wrapper(*a, **k):
            t0 = time.thread_time()
            try:
                return fn(*a, **k)
            finally:
                spent[key] += time.thread_time() - t0
        return wrapper

    occupancy.ObstacleMap.integrate = timed("map", integrate)
    ex_mod.Executor._look_from_elsewhere = timed("views", elsewhere)
    rows = []
    try:
        breakfasts = load_preset(preset_path("paper-7"), catalog)
        for k in range(n):
            items = list(breakfasts[k % len(breakfasts)].items)
            spent.update(map=0.0, views=0.0)
            t0 = time.thread_time()
            r = run_setup(items, seed=day_seed(0, k + 1), catalog=catalog, scene=scene, detect=detect)
            rows.append({"items": items, "correct": r.correct, "cpu_s": time.thread_time() - t0,
                         "map_cpu_s": spent["map"], "base_views_cpu_s": spent["views"]})
    finally:
        occupancy.ObstacleMap.integrate, ex_mod.Executor._look_from_elsewhere = integrate, elsewhere
    med = lambda key: statistics.median(r[key] for r in rows)  # noqa: E731
    return {"setups": rows, "median_cpu_s": med("cpu_s"), "median_map_cpu_s": med("map_cpu_s"),
            "median_base_views_cpu_s": med("base_views_cpu_s"),
            "mean_map_cpu_s": statistics.mean(r["map_cpu_s"] for r in rows),
            "mean_base_views_cpu_s": statistics.mean(r["base_views_cpu_s"] for r in rows)}


LAYOUT_OBJECTS = ("milk", "juice", "cup", "cereal", "bowl", "spoon", "banana", "honey", "jam", "apple", "orange")


def unseen_layouts(n: int) -> dict:
    """Setups on households drawn by world/layouts.py: correct, contacts, notes."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.memory.episodic import load_preset
    from breakfast_cli.sessions.episode import default_detector, run_setup
    from breakfast_cli.world.layouts import cluttered_layout, write_layout

    catalog = load_catalog()
    detect = default_detector(catalog)
    breakfasts = load_preset(preset_path("paper-7"), catalog)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(n):
            doc = cluttered_layout(1000 + i, catalog, LAYOUT_OBJECTS, distractors=8)
            scene = load_scene(write_layout(doc, Path(tmp) / f"layout-{i}.yaml"), catalog)
            items = list(breakfasts[i % len(breakfasts)].items)
            r = run_setup(items, seed=1000 + i, catalog=catalog, scene=scene, detect=detect).to_json()
            rows.append({"layout": 1000 + i, "items": items, "correct": r["correct"], "contacts": r.get("contacts"),
                         "notes": [f"{o['item']}: {o['note']}" for o in r["objects"] if o["note"]]})
    return {"setups": rows, "correct": sum(r["correct"] for r in rows)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0..9")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--configs", default=None, help=f"robot:household,... (default {DEFAULT_CONFIGS}; none "
                                                      "when only --layouts or --cost is asked for)")
    ap.add_argument("--no-recovery", action="store_true")
    ap.add_argument("--code", type=Path, default=None, help="another checkout to run (e.g. a worktree of an older main)")
    ap.add_argument("--from-json", nargs="*", default=None)
    ap.add_argument("--cost", type=int, default=0)
    ap.add_argument("--layouts", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    out = {"configs": []}
    if args.layouts:
        out["layouts"] = unseen_layouts(args.layouts)
    if args.from_json:
        for path in args.from_json:
            out["configs"].append({"label": Path(path).name, **summarise(json.loads(Path(path).read_text()))})
    else:
        configs = args.configs if args.configs is not None else ("" if args.layouts or args.cost else DEFAULT_CONFIGS)
        for cfg in [c for c in configs.split(",") if c]:
            robot, household = cfg.split(":")
            doc = run_config(robot, household, args.seeds, args.workers, not args.no_recovery, args.code)
            out["configs"].append({"label": f"{robot}:{household}", **summarise(doc)})
    if args.cost:
        out["cost"] = cost(args.cost)
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    for s in out["configs"]:
        print_summary(s, s["label"])
    if args.layouts:
        lay = out["layouts"]
        print(f"\nunseen cluttered layouts: {lay['correct']} of {len(lay['setups'])} setups correct")
        for r in lay["setups"]:
            c = r["contacts"] or {}
            print(f"  layout {r['layout']}: {'ok ' if r['correct'] else 'no '} {','.join(r['items'])}  contacts "
                  f"{c.get('distractors', '-')}/{c.get('other_objects', '-')}/{c.get('knocked_over', '-')}/"
                  f"{c.get('moved', '-')}  {'; '.join(r['notes'])[:120]}")
    if args.cost:
        c = out["cost"]
        print(f"\ncost over {len(c['setups'])} cluttered setups (CPU s of the robot's thread, median / mean): "
              f"whole setup {c['median_cpu_s']:.1f}; obstacle map {c['median_map_cpu_s']:.2f} / "
              f"{c['mean_map_cpu_s']:.2f}; base views {c['median_base_views_cpu_s']:.2f} / "
              f"{c['mean_base_views_cpu_s']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
