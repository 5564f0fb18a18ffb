"""Load time of the largest file each reader accepts: a catalog of MAX_OBJECTS objects just under
CATALOG_LIMITS, a preset of MAX_BREAKFASTS breakfasts under BREAKFASTS_LIMITS (`teach --from-file`),
the store's memory.yaml that teach writes from it (`memory list`), and a scene of MAX_TABLES tables
of MAX_SLOTS slots.  Each is loaded through the library (CPU and wall seconds, medians of --repeats)
and through the command (a fresh process, wall seconds), so validation stays linear in the size.

    .venv/bin/python bench/bench_load.py              # 3 repeats
    .venv/bin/python bench/bench_load.py --repeats 5
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def largest_catalog(path: Path) -> int:
    """MAX_OBJECTS objects, each a full entry (label and all), padded to just under the byte limit."""
    from breakfast_cli.base.limits import MAX_OBJECTS
    from breakfast_cli.base.yamlio import CATALOG_LIMITS

    lines = ["schema_version: 1", "objects:"]
    for i in range(MAX_OBJECTS):
        kind = "food" if i % 2 else "utensil"
        lines.append(f"  - {{name: obj_{i}, kind: {kind}, graspable: true, shape: box, size: [0.05, 0.05, 0.1], "
                     f"colour: [0.8, 0.4, 0.2], mass: 0.2}}")
    text = "\n".join(lines) + "\n"
    pad = CATALOG_LIMITS.max_bytes - len(text.encode()) - 1
    text += "#" * max(0, pad - 1) + "\n" if pad > 1 else ""
    path.write_text(text)
    return len(text.encode())


def largest_preset(path: Path, catalog) -> int:
    """MAX_BREAKFASTS distinct breakfasts over the catalog's objects, under the byte limit."""
    from breakfast_cli.base.limits import MAX_BREAKFASTS
    from breakfast_cli.base.yamlio import BREAKFASTS_LIMITS

    names = catalog.foods + catalog.utensils  # bit 0, always set, is a food: every set is a breakfast
    lines = ["schema_version: 1", "breakfasts:"]
    for i in range(MAX_BREAKFASTS):
        bits = 2 * i + 1  # distinct numbers, distinct item sets
        items = [n for k, n in enumerate(names) if bits >> k & 1]
        lines.append(f"  - {{name: breakfast-{i}, items: [{', '.join(items)}]}}")
    text = "\n".join(lines) + "\n"
    assert len(text.encode()) <= BREAKFASTS_LIMITS.max_bytes
    path.write_text(text)
    return len(text.encode())


def largest_scene(path: Path) -> int:
    """MAX_TABLES tables on a grid in the largest room, the dining one with MAX_SLOTS slots, and
    MAX_ON_TABLE distractors on each kitchen table (every pair of footprints checked)."""
    import yaml

    from breakfast_cli.house.scene import MAX_ON_TABLE, MAX_ROOM_M, MAX_SLOTS, MAX_TABLES

    tables, distractors = [], []
    side = 1.6  # a table 1.6 m square holds 64 distractors of 0.1 m on a 0.2 m grid
    for k in range(MAX_TABLES):
        cx, cy = -12.0 + 3.0 * (k % 8), -9.0 + 3.0 * (k // 8)
        t = {"name": f"t{k}", "role": "dining" if k == 0 else "kitchen", "center": [cx, cy],
             "size": [side, side, 0.75], "yaw": 0.0, "approach": [cx + 1.2, cy, 3.14159265]}
        if k == 0:
            t["slots"] = [[-0.7 + 0.2 * (i % 8), -0.7 + 0.2 * (i // 8)] for i in range(MAX_SLOTS)]
        else:
            for i in range(MAX_ON_TABLE - (k == 1)):  # t1's last place is the milk's
                distractors.append({"name": f"d{k}_{i}", "table": f"t{k}", "at": [-0.7 + 0.2 * (i % 8),
                                    -0.7 + 0.2 * (i // 8)], "shape": "box", "size": [0.1, 0.1, 0.1],
                                    "colour": [0.5, 0.5, 0.5]})
        tables.append(t)
    doc = {"schema_version": 1, "room": {"size": [MAX_ROOM_M, MAX_ROOM_M]}, "robot": {"start": [0.0, 0.0, 0.0]},
           "tables": tables, "objects": {"milk": {"table": "t1", "at": [0.7, 0.7]}}, "distractors": distractors}
    text = yaml.safe_dump(doc, default_flow_style=None)
    path.write_text(text)
    return len(text.encode())


def timed(fn, repeats: int) -> tuple[float, float]:
    walls, cpus = [], []
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return statistics.median(walls), statistics.median(cpus)


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def command_times(argv_for, env, repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of `breakfast ARGV` in a fresh process (argv_for(r): repeat r's)."""
    walls, cpus = [], []
    for r in range(repeats):
        args = argv_for(r)
        t0, c0 = time.perf_counter(), _children_cpu()
        proc = subprocess.run([sys.executable, "-m", "breakfast_cli", *map(str, args)], capture_output=True, text=True,
                              env=env)
        walls.append(time.perf_counter() - t0)
        cpus.append(_children_cpu() - c0)
        if proc.returncode != 0:
            raise SystemExit(f"breakfast {' '.join(map(str, args))} failed: {proc.stderr.strip()}")
    return statistics.median(walls), statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.resources import DEFAULT_CATALOG
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.memory import episodic
    from breakfast_cli.memory.store import Store

    with tempfile.TemporaryDirectory(prefix="bench-load-") as tmp:
        tmp = Path(tmp)
        cat_path, preset_path, scene_path = tmp / "catalog.yaml", tmp / "preset.yaml", tmp / "scene.yaml"
        rows = []
        size = largest_catalog(cat_path)
        w, c = timed(lambda: load_catalog(cat_path), args.repeats)
        big = load_catalog(cat_path)
        rows.append(("catalog", f"{len(big)} objects", size, w, c))
        shipped = load_catalog(DEFAULT_CATALOG)
        size = largest_preset(preset_path, shipped)
        w, c = timed(lambda: episodic.load_preset(preset_path, shipped), args.repeats)
        n = len(episodic.load_preset(preset_path, shipped))
        rows.append(("preset", f"{n} breakfasts", size, w, c))
        store = Store(tmp / "store", durable=False)
        episodic.teach(store, shipped, episodic.load_preset(preset_path, shipped))
        mem_size = store.path(episodic.FILE).stat().st_size
        w, c = timed(lambda: episodic.load(store, shipped), args.repeats)
        rows.append(("memory.yaml", f"{n} breakfasts", mem_size, w, c))
        size = largest_scene(scene_path)
        w, c = timed(lambda: load_scene(scene_path, shipped), args.repeats)
        rows.append(("scene", f"{len(load_scene(scene_path, shipped).tables)} tables", size, w, c))

        env = {**os.environ, "BREAKFAST_HOME": str(tmp / "cmd-home")}
        commands = [
            ("memory list, largest catalog",
             lambda r: ["--home", tmp / "h1", "--catalog", cat_path, "memory", "list"]),
            ("teach --from-file --json, largest preset",  # a fresh store each time: teach refuses names it has
             lambda r: ["--home", tmp / f"t{r}", "teach", "--from-file", preset_path, "--json"]),
            ("memory list --json, its memory", lambda r: ["--home", tmp / "store", "memory", "list", "--json"]),
        ]
        cmd_rows = [(label, *command_times(argv_for, env, args.repeats)) for label, argv_for in commands]

    print(f"bench_load: the largest file each reader accepts, median of {args.repeats}\n")
    print(f"{'reader':<14} {'holds':<18} {'bytes':>10} {'wall s':>8} {'CPU s':>8}")
    for kind, holds, size, w, c in rows:
        print(f"{kind:<14} {holds:<18} {size:>10} {w:>8.2f} {c:>8.2f}")
    print(f"\n{'command (a fresh process)':<42} {'wall s':>8} {'CPU s':>8}")
    for label, w, c in cmd_rows:
        print(f"{label:<42} {w:>8.2f} {c:>8.2f}")


if __name__ == "__main__":
    main()
