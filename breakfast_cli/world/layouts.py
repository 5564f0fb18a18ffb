"""Cluttered households the robot has never seen: seeded layouts, for tests and benchmarks.

The shipped cluttered household (sim_scenes/household_cluttered.yaml) is one layout; a robot
tuned to it proves little.  This draws others: the tidy household's rooms and tables, the
chosen catalog objects on the kitchen tables at seeded positions and yaws, and distractors
(bottles, jars, tubs, fruit-like balls, boxes of random size and colour) among them, every
footprint kept MIN_GAP_DRAWN clear of the others and of the table's edge.

    doc = cluttered_layout(seed, catalog, objects=("milk", "juice", "cup"), distractors=6)
    path = write_layout(doc, tmp_path / "scene.yaml")       # then load_scene(path, catalog)
    doc = fixed_layout({"honey": ("kitchen-1", (-0.2, 0.0), 0.0)}, [distractor dicts])
    doc = lookalike_layout(seed, catalog, objects=("milk", "cup", "cereal", "honey"))

`lookalike_layout` is the household the robot was never taught for: beside the objects it
fetches stand things the catalog does not have that look like them (an oat drink in the
milk's carton, a mug of the cup's size, a muesli box beside the cereal, jars of other
spreads: house/lookalikes.py, from the appearances held out of the detector's training), and
a share of the objects stand at the back of a table or at its ends.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from breakfast_cli.house.footprint import footprint, overhang, separation

MIN_GAP_DRAWN = 0.012  # m between drawn footprints (a lived-in table, but a hand can get in)
EDGE_KEEP = 0.03  # m from the table's edge
MAX_TRIES = 200

TABLES = [
    {"name": "kitchen-1", "role": "kitchen", "center": [3.0, -1.8], "size": [0.6, 1.2, 0.75], "yaw": 0.0,
     "approach": [2.05, -1.8, 0.0]},
    {"name": "kitchen-2", "role": "kitchen", "center": [3.0, 0.0], "size": [0.6, 1.2, 0.75], "yaw": 0.0,
     "approach": [2.05, 0.0, 0.0]},
    {"name": "kitchen-3", "role": "kitchen", "center": [3.0, 1.8], "size": [0.6, 1.2, 0.75], "yaw": 0.0,
     "approach": [2.05, 1.8, 0.0]},
    {"name": "dining", "role": "dining", "center": [-2.5, 0.0], "size": [0.8, 1.4, 0.75], "yaw": 0.0,
     "approach": [-1.55, 0.0, 3.14159265],
     "slots": [[0.18, -0.50], [0.18, -0.25], [0.18, 0.00], [0.18, 0.25], [0.18, 0.50],
               [-0.12, -0.375], [-0.12, -0.125], [-0.12, 0.125], [-0.12, 0.375]]},
]

DISTRACTOR_KINDS = (  # shape, (min size), (max size)
    ("cylinder", (0.045, 0.045, 0.14), (0.09, 0.09, 0.30)),  # bottles, jars, mills
    ("box", (0.06, 0.08, 0.05), (0.14, 0.22, 0.22)),  # tubs, tins, boxes
    ("sphere", (0.045, 0.045, 0.045), (0.07, 0.07, 0.07)),  # fruit-like
)


def _base(objects: dict, distractors: list, tables=None) -> dict:
    return {"schema_version": 1, "room": {"size": [8.0, 6.0]}, "robot": {"start": [0.0, 0.0, 0.0]},
            "tables": [dict(t) for t in (TABLES if tables is None else tables)], "objects": objects,
            "distractors": distractors}


def fixed_layout(objects: dict, distractors=(), tables=None) -> dict:
    """A scene document from {name: (table, (x, y), yaw)} and distractor dicts (scene-file
    form), on TABLES or the given table dicts."""
    return _base({n: {"table": t, "at": [float(at[0]), float(at[1])], "yaw": float(yaw)}
                  for n, (t, at, yaw) in objects.items()}, [dict(d) for d in distractors], tables)


def cluttered_layout(seed: int, catalog, objects, distractors: int = 6, tables=("kitchen-1", "kitchen-2", "kitchen-3"),
                     region=(0.45, 1.0)) -> dict:
    """A seeded cluttered scene document: `objects` spread over `tables`, `distractors`
    random clutter among them, inside `region` (the share of the table's depth and width used,
    from the robot's side)."""
    rng = np.random.default_rng([seed, 0xC1A7])
    placed: dict[str, list] = {t: [] for t in tables}
    sizes = {t["name"]: t["size"] for t in TABLES}

    def draw(table, shape, size):
        sx, sy = sizes[table][0] / 2, sizes[table][1] / 2
        for _ in range(MAX_TRIES):
            x = rng.uniform(-sx, -sx + 2 * sx * region[0])
            y = rng.uniform(-sy * region[1], sy * region[1])
            yaw = float(rng.uniform(-math.pi, math.pi)) if shape == "box" else 0.0
            fp = footprint(shape, size, x, y, yaw)
            if overhang(fp, sx - EDGE_KEEP, sy - EDGE_KEEP) > 0:
                continue
            if all(separation(fp, other) >= MIN_GAP_DRAWN for other in placed[table]):
                placed[table].append(fp)
                return [round(float(x), 3), round(float(y), 3)], round(yaw, 3)
        return None

    obj_docs = {}
    for i, name in enumerate(objects):
        obj = catalog.get(name)
        table = tables[int(rng.integers(len(tables)))]
        got = draw(table, obj.shape, obj.size)
        if got is None:
            raise ValueError(f"no room for the {name} on {table}")
        obj_docs[name] = {"table": table, "at": got[0], "yaw": got[1]}
    dis = []
    dis.extend(_clutter(rng, tables, draw, distractors))
    return _base(obj_docs, dis)


def _clutter(rng, tables, draw, distractors: int) -> list[dict]:
    """Up to `distractors` seeded boxes, cylinders and balls where `draw` finds room (one that finds
    none is left out), in the order of their draws."""
    out = []
    for k in range(distractors):
        shape, lo, hi = DISTRACTOR_KINDS[int(rng.integers(len(DISTRACTOR_KINDS)))]
        size = [round(float(v), 3) for v in rng.uniform(lo, hi)]
        if shape != "box":
            size[1] = size[0]
        if shape == "sphere":
            size = [size[0]] * 3
        table = tables[int(rng.integers(len(tables)))]
        got = draw(table, shape, size)
        if got is not None:
            out.append({"name": f"clutter_{k}", "table": table, "at": got[0], "yaw": got[1], "shape": shape,
                        "size": size, "colour": [round(float(v), 2) for v in rng.uniform(0.1, 0.95, 3)],
                        "mass": round(float(rng.uniform(0.1, 0.8)), 2)})
    return out


LOOKALIKE_OF = {"milk": "oat_drink", "juice": "oat_drink", "cup": "mug", "cereal": "muesli", "granola": "muesli",
                "honey": "spread_jar", "jam": "spread_jar", "peanut_butter": "spread_jar"}
BESIDE = (0.0, 0.06)  # m of free gap between a look-alike and the object it resembles
WHERE = (("front", 0.4), ("back", 0.3), ("end", 0.3))  # where on its table an object is drawn
EXTRA_JARS = 2  # jars of other spreads besides the look-alikes of the spreads fetched


def lookalike_layout(seed: int, catalog, objects, distractors: int = 3,
                     tables=("kitchen-1", "kitchen-2", "kitchen-3")) -> dict:
    """A seeded scene document: `objects` on `tables` (a share at a table's back or its ends),
    a non-catalog look-alike beside each object that has a kind of look-alike
    (LOOKALIKE_OF), EXTRA_JARS jars of other spreads and `distractors` plain clutter, every
    footprint MIN_GAP_DRAWN clear of the others and EDGE_KEEP of the table's edge."""
    from breakfast_cli.house.lookalikes import label_doc, lookalike_design

    rng = np.random.default_rng([seed, 0x100C])
    placed: dict[str, list] = {t: [] for t in tables}
    sizes = {t["name"]: t["size"] for t in TABLES}

    def fits(table, fp) -> bool:
        sx, sy = sizes[table][0] / 2, sizes[table][1] / 2
        return overhang(fp, sx - EDGE_KEEP, sy - EDGE_KEEP) <= 0 and \
            all(separation(fp, other) >= MIN_GAP_DRAWN for other in placed[table])

    def draw(table, shape, size, where="front", near=None):
        sx, sy = sizes[table][0] / 2, sizes[table][1] / 2
        for _ in range(MAX_TRIES):
            yaw = float(rng.uniform(-math.pi, math.pi)) if shape == "box" else 0.0
            if near is not None:  # beside another footprint, a hand's width or less apart
                ang = rng.uniform(-math.pi, math.pi)
                r = (max(near[1][:2]) + max(size[:2])) / 2 + rng.uniform(*BESIDE)
                x, y = near[0][0] + r * math.cos(ang), near[0][1] + r * math.sin(ang)
            elif where == "back":  # the far third from the robot's side (-x is its side)
                x, y = rng.uniform(sx / 3, sx), rng.uniform(-sy, sy)
            elif where == "end":  # the outer sixth at either end of the table
                x, y = rng.uniform(-sx, sx), rng.choice([-1, 1]) * rng.uniform(2 * sy / 3, sy)
            else:
                x, y = rng.uniform(-sx, 0.0), rng.uniform(-2 * sy / 3, 2 * sy / 3)
            fp = footprint(shape, size, x, y, yaw)
            if fits(table, fp):
                placed[table].append(fp)
                return [round(float(x), 3), round(float(y), 3)], round(yaw, 3)
        return None

    names, weights = zip(*WHERE)
    obj_docs, dis = {}, []
    for name in objects:
        obj = catalog.get(name)
        table = tables[int(rng.integers(len(tables)))]
        where = str(rng.choice(names, p=np.asarray(weights) / sum(weights)))
        got = draw(table, obj.shape, obj.size, where) or draw(table, obj.shape, obj.size)
        if got is None:
            raise ValueError(f"no room for the {name} on {table}")
        obj_docs[name] = {"table": table, "at": got[0], "yaw": got[1]}

    def add(kind, of, table, near=None):
        design = lookalike_design(rng, of, f"{kind}_{len(dis)}", held_out=True)
        got = draw(table, design.shape, design.size, near=near)
        if got is None:
            return
        doc = {"name": design.name, "table": table, "at": got[0], "yaw": got[1], "shape": design.shape,
               "size": list(design.size), "colour": list(design.colour), "mass": round(float(design.mass), 2)}
        if design.label is not None:
            doc["label"] = label_doc(design.label)
        dis.append(doc)

    for name in objects:
        kind = LOOKALIKE_OF.get(name)
        if kind is not None:
            d = obj_docs[name]
            add(kind, catalog.get(name), d["table"], near=(d["at"], catalog.get(name).size))
    spreads = [n for n in ("honey", "jam", "peanut_butter") if n in catalog]
    for _ in range(EXTRA_JARS if spreads else 0):
        add("spread_jar", catalog.get(spreads[int(rng.integers(len(spreads)))]), tables[int(rng.integers(len(tables)))])
    dis.extend(_clutter(rng, tables, draw, distractors))
    return _base(obj_docs, dis)


def write_layout(doc: dict, path: Path) -> Path:
    import yaml

    path = Path(path)
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path
