"""Benchmark (issue 32): Experiment 1 in households with things the robot never learned, and
what its own report says.

    .venv/bin/python bench/bench_openset.py [--seeds 0..2] [--configs realistic:tidy,ideal:cluttered,...]
        [--layouts 4] [--layout-robots realistic,ideal] [--code DIR] [--workers 1] [--json OUT]
    .venv/bin/python bench/bench_openset.py --from-json DOC.json [...]   # saved simulate-days --json
        # documents (CPU seconds from a DOC.time beside each: GNU time's "%e wall %U user %S sys")

Per configuration: simulate-days --sim --days 15 --json in a subprocess (this checkout, or
--code DIR: another checkout's code, e.g. a worktree of main, run on the same scene files).
--layouts N also runs, per robot in --layout-robots, Experiment 1 on N households drawn by
world/layouts.lookalike_layout (seeds 1000 + i, drawn by THIS checkout's code: Table I's
objects, juice and jam, a non-catalog look-alike of held-out appearance beside each object
that has one, two more jars of other spreads, three plain distractors; objects at the backs
and ends of the tables), one protocol seed per layout (seed i).

It prints correct setups per seed and their mean, PE / ME / GE per object, failed objects,
silent failures (not delivered, yet believed delivered: the robot's `believed_delivered`;
main's robot reports no belief, so for both the failures with an empty note are given too),
contacts per setup, and CPU seconds per setup (the subprocess's own, children included).
Nothing here is tuned to a seed or a layout.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

from _common import run_breakfast_json

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

LAYOUT_OBJECTS = ("milk", "juice", "cup", "cereal", "bowl", "spoon", "banana", "honey", "jam", "apple", "orange")
CONTACT_KEYS = ("distractors", "other_objects", "knocked_over", "moved")


def run(args: list[str], code: Path | None, scene: Path | None = None) -> dict:
    pre = ["--scene", str(scene)] if scene is not None else []
    return run_breakfast_json([*pre, *args], code)


def days_args(robot: str, seeds: str, workers: int, household: str | None) -> list[str]:
    return (["simulate-days", "--sim", "--days", "15", "--stm-every", "5", "--stm-days", "5", "--preset", "paper-7",
             "--seeds", seeds, "--workers", str(workers), "--robot", robot, "--json"]
            + (["--household", household] if household else []))


def summarise(docs: list[dict]) -> dict:
    runs = [r for doc in docs for r in doc["runs"]]
    days = [d for r in runs for d in r["days"]]
    per_seed = [sum(bool(d["correct"]) for d in r["days"]) for r in runs]
    objects: dict[str, dict] = {}
    failed = silent = unexplained = 0
    mistaken: dict[str, int] = {}
    for d in days:
        for o in d["objects"]:
            if o.get("user_fetch"):
                continue
            row = objects.setdefault(o["item"], {"n": 0, "pe": 0, "me": 0, "ge": 0})
            row["n"] += 1
            for e in ("pe", "me", "ge"):
                row[e] += bool(o[e])
            if not o["delivered"]:
                failed += 1
                silent += bool(o.get("silent"))
                unexplained += not o.get("note")
            if o.get("mistaken_for"):
                key = f"{o['item']}->{o['mistaken_for']}"
                mistaken[key] = mistaken.get(key, 0) + 1
    cpu = sum(doc["_cpu_s"] for doc in docs)
    return {"seeds": [r["seed"] for r in runs], "correct_per_seed": per_seed,
            "mean_correct": statistics.mean(per_seed) if per_seed else 0.0, "setups": len(days),
            "objects": objects, "failed_objects": failed, "silent_failures": silent,
            "failed_with_empty_note": unexplained, "mistaken_for": mistaken,
            "has_belief": any("believed_delivered" in o for d in days for o in d["objects"]),
            "contacts_per_setup": {k: sum((d.get("contacts") or {}).get(k, 0) for d in days) / max(1, len(days))
                                   for k in CONTACT_KEYS},
            "cpu_seconds": cpu, "cpu_seconds_per_setup": cpu / max(1, len(days)),
            "wall_seconds": sum(doc["_wall_s"] for doc in docs)}


def show(label: str, s: dict) -> None:
    print(f"\n== {label}: seeds {s['seeds']} ({s['setups']} setups)")
    print(f"correct per seed: {s['correct_per_seed']}  mean {s['mean_correct']:.1f}/15")
    print("  " + "  ".join(f"{n} {r['pe']}/{r['me']}/{r['ge']} of {r['n']}" for n, r in s["objects"].items())
          + "   (PE/ME/GE)")
    belief = (f"silent (believed delivered) {s['silent_failures']}" if s["has_belief"]
              else "silent: the robot reports no belief")
    print(f"failed objects {s['failed_objects']}: {belief}; with an empty note {s['failed_with_empty_note']}")
    print(f"picks at a look-alike's place: {s['mistaken_for'] or 'none'}")
    c = s["contacts_per_setup"]
    print("contacts per setup: " + ", ".join(f"{k} {c[k]:.2f}" for k in CONTACT_KEYS))
    print(f"CPU {s['cpu_seconds']:.0f} s ({s['cpu_seconds_per_setup']:.1f} per setup), wall {s['wall_seconds']:.0f} s")


def save(folder: Path | None, name: str, doc: dict) -> None:
    """Keep one simulate-days document (for reading its notes later), if asked."""
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / f"{name}.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0..2")
    ap.add_argument("--configs", default="realistic:tidy,ideal:tidy,realistic:cluttered,ideal:cluttered")
    ap.add_argument("--layouts", type=int, default=0)
    ap.add_argument("--first-layout", type=int, default=0, help="start at layout 1000 + this (split a run over processes)")
    ap.add_argument("--layout-robots", default="realistic,ideal")
    ap.add_argument("--code", type=Path, default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--json", type=Path, default=None, help="write the summaries here")
    ap.add_argument("--save-docs", type=Path, default=None, help="write each simulate-days document here")
    ap.add_argument("--from-json", type=Path, nargs="*", default=None)
    a = ap.parse_args(argv)
    out = {}
    if a.from_json:
        for path in a.from_json:
            doc = json.loads(path.read_text(encoding="utf-8"))
            t = path.with_suffix(".time")
            f = t.read_text().split() if t.is_file() else []
            doc["_cpu_s"] = float(f[2]) + float(f[4]) if len(f) >= 6 else 0.0
            doc["_wall_s"] = float(f[0]) if f else 0.0
            s = summarise([doc])
            show(f"{path.stem}: {doc.get('robot')} robot, {doc.get('household')} household", s)
            out[path.stem] = s
        if a.json:
            a.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
        return 0
    for cfg in filter(None, a.configs.split(",")):
        robot, household = cfg.split(":")
        doc = run(days_args(robot, a.seeds, a.workers, household), a.code)
        save(a.save_docs, f"{robot}-{household}", doc)
        s = summarise([doc])
        show(f"{robot} robot, {household} household", s)
        out[cfg] = s
    if a.layouts:
        from breakfast_cli.house.catalog import load_catalog
        from breakfast_cli.world.layouts import lookalike_layout, write_layout

        catalog = load_catalog()
        with tempfile.TemporaryDirectory() as tmp:
            ids = range(a.first_layout, a.first_layout + a.layouts)
            scenes = [write_layout(lookalike_layout(1000 + i, catalog, LAYOUT_OBJECTS), Path(tmp) / f"layout-{i}.yaml")
                      for i in ids]
            for robot in filter(None, a.layout_robots.split(",")):
                docs = []
                for i, scene in zip(ids, scenes):
                    docs.append(run(days_args(robot, f"{i}..{i}", a.workers, None), a.code, scene))
                    save(a.save_docs, f"{robot}-layout-{1000 + i}", docs[-1])  # as each is done
                s = summarise(docs)
                show(f"{robot} robot, {a.layouts} look-alike layouts ({1000 + ids[0]}..{1000 + ids[-1]})", s)
                out[f"{robot}:lookalike-layouts"] = s
    if a.json:
        a.json.write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
