"""The household scene file (sim_scenes/household.yaml) as plain, validated data.

Read by the task planner (which table holds what, where the slots are) and by
the PyBullet world builder.  No physics here.

Besides the catalog objects (`objects:`, each on a kitchen table at `at` with an optional
`yaw`), a scene may list `distractors:`: things of the household that are no catalog object
(an oil bottle, a toaster, a vase), each with its own name, table, position, optional yaw,
shape, size, colour, optional mass and optional printed label.  The robot never fetches
them; its perception must tell them from what it looks for.  With a catalog, nothing may
start inside anything else or over a table's edge, and no distractor may stand on a place
slot.  `floor_obstacles:` (house/floor_obstacles.py) are things left on the floor after the
robot's map was made: a bag, a chair.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError, closest
from breakfast_cli.base.yamlio import SCENE_LIMITS, check_schema, read_yaml
from breakfast_cli.house.catalog import SHAPES, Catalog, CatalogObject, Label, parse_label
from breakfast_cli.house.footprint import footprint, overhang, separation

ROLES = ("kitchen", "dining")
TOP_LEVEL = {"schema_version", "room", "robot", "tables", "objects", "distractors", "floor_obstacles"}
PLACEMENT_FIELDS = {"table", "at", "yaw"}
DISTRACTOR_FIELDS = {"name", "table", "at", "yaw", "shape", "size", "colour", "mass", "label"}
DISTRACTOR_DENSITY = 400.0  # kg/m^3 of the bounding box when no mass is given (a half-full packet)
MIN_GAP = 0.002  # m between two footprints at the start
SLOT_KEEP_OUT = 0.12  # m: side of the square around a place slot a distractor must leave free
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class Table:
    name: str
    role: str
    center: tuple[float, float]
    size: tuple[float, float, float]  # x extent, y extent, height (top surface z)
    yaw: float
    approach: tuple[float, float, float]  # base pose (x, y, yaw) for working here
    slots: tuple[tuple[float, float], ...] = ()  # local (x, y) place slots (dining)

    def to_world(self, local_xy) -> tuple[float, float]:
        """A point on the table top from the table frame to the world frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        x, y = local_xy
        return (self.center[0] + c * x - s * y, self.center[1] + s * x + c * y)


@dataclass(frozen=True)
class Placement:
    table: str
    at: tuple[float, float]  # local to the table
    yaw: float = 0.0  # rad, in the table's frame (the world builder adds seeded jitter)


@dataclass(frozen=True)
class Distractor:
    """Household clutter that is no catalog object: never fetched, to be told apart."""

    name: str
    table: str
    at: tuple[float, float]
    yaw: float
    shape: str
    size: tuple[float, float, float]
    colour: tuple[float, float, float]
    mass: float
    label: Label | None = None

    def as_object(self) -> CatalogObject:
        """The same entry in catalog form, for the model builders (never added to a catalog)."""
        return CatalogObject(self.name, "utensil", False, self.shape, self.size, self.colour, self.mass, self.label)


@dataclass(frozen=True)
class Scene:
    room: tuple[float, float]
    robot_start: tuple[float, float, float]
    tables: dict[str, Table]
    objects: dict[str, Placement]
    source: str
    distractors: dict[str, Distractor] = field(default_factory=dict)
    # things on the floor the robot's map lacks (house/floor_obstacles.py); the world only
    floor_obstacles: dict = field(default_factory=dict)

    @property
    def dining(self) -> Table:
        return next(t for t in self.tables.values() if t.role == "dining")

    def table_of(self, item: str) -> Table:
        if item not in self.objects:
            raise BreakfastError(f"the scene {self.source} has no '{item}' on any table")
        return self.tables[self.objects[item].table]


# Bounds that keep a hand-written scene a household the simulator can build in bounded
# time and memory (the floor map is a 5 cm grid over the room: 30 m x 30 m is 360,000 cells).
MAX_ROOM_M = 30.0
MAX_TABLES = 32
MAX_SLOTS = 64
MAX_ON_TABLE = 64  # catalog objects and distractors standing on one table (a kitchen table holds ~16)


def _nums(value, n, what, where, bound: float = MAX_ROOM_M) -> tuple[float, ...]:
    if (
        not isinstance(value, (list, tuple))
        or len(value) != n
        or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    ):
        raise BreakfastError(f"{where}: {what} must be a list of {n} numbers")
    if not all(math.isfinite(v) and abs(v) <= bound for v in value):
        raise BreakfastError(f"{where}: {what} must be finite numbers of at most {bound:g} in size")
    return tuple(float(v) for v in value)


def _mapping(doc, key, src) -> dict:
    value = doc.get(key)
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise BreakfastError(f"{src}: '{key}' must be a mapping")
    return value


def _angle(value, where) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or abs(value) > 100:
        raise BreakfastError(f"{where}: yaw must be a number (radians), finite and at most 100 in size")
    return float(value)


def _yaw(raw, where) -> float:
    return _angle(raw.get("yaw", 0.0), where)


def _unknown(raw, known, where) -> None:
    from breakfast_cli.base.yamlio import check_keys  # never prints a foreign file's keys

    check_keys(raw, where, sorted(known), "field")


def _on_table(at, tables, raw, where, roles=("kitchen",)) -> Table:
    if raw.get("table") not in tables:
        raise BreakfastError(f"{where}: 'table' must name one of {', '.join(tables)}")
    table = tables[raw["table"]]
    if table.role not in roles:
        raise BreakfastError(f"{where}: objects start on a kitchen table, not '{table.name}'")
    if abs(at[0]) > table.size[0] / 2 or abs(at[1]) > table.size[1] / 2:
        raise BreakfastError(f"{where}: position {at} is off the table top of '{table.name}'")
    return table


def _parse_distractor(raw, tables, where) -> Distractor:
    if not isinstance(raw, dict) or not isinstance(raw.get("name"), str) or not _NAME.match(raw["name"]):
        raise BreakfastError(f"{where}: each distractor needs a name of lower-case letters, digits and _")
    where = f"{where} ({raw['name']})"
    _unknown(raw, DISTRACTOR_FIELDS, where)
    missing = {"table", "at", "shape", "size", "colour"} - raw.keys()
    if missing:
        raise BreakfastError(f"{where}: missing field(s) {', '.join(sorted(missing))}")
    if raw["shape"] not in SHAPES:
        raise BreakfastError(f"{where}: shape must be one of {', '.join(SHAPES)}")
    size = _nums(raw["size"], 3, "size", where)
    if not all(0.0 < v <= 1.0 for v in size):
        raise BreakfastError(f"{where}: size must be in metres, each in (0, 1]")
    colour = _nums(raw["colour"], 3, "colour", where)
    if not all(0.0 <= c <= 1.0 for c in colour):
        raise BreakfastError(f"{where}: colour must be RGB values in 0..1")
    mass = raw.get("mass")
    if mass is None:
        mass = min(3.0, max(0.05, DISTRACTOR_DENSITY * size[0] * size[1] * size[2]))
    elif isinstance(mass, bool) or not isinstance(mass, (int, float)) or not 0 < mass <= 50:
        raise BreakfastError(f"{where}: mass must be in kg, in (0, 50]")
    label = parse_label(raw["label"], raw["shape"], where) if raw.get("label") is not None else None
    at = _nums(raw["at"], 2, "at", where)
    table = _on_table(at, tables, raw, where, roles=ROLES)
    return Distractor(raw["name"], table.name, at, _yaw(raw, where), raw["shape"], size, colour, float(mass), label)


def _check_layout(scene: "Scene", catalog: Catalog) -> None:
    """Nothing starts inside anything else, over a table's edge, or (a distractor) on a slot."""
    src = scene.source
    per_table: dict[str, list] = {}
    for name, place in scene.objects.items():
        obj = catalog.get(name)
        per_table.setdefault(place.table, []).append(
            (name, footprint(obj.shape, obj.size, place.at[0], place.at[1], place.yaw)))
    for d in scene.distractors.values():
        per_table.setdefault(d.table, []).append((d.name, footprint(d.shape, d.size, d.at[0], d.at[1], d.yaw)))
    for tname, items in per_table.items():
        t = scene.tables[tname]
        if len(items) > MAX_ON_TABLE:  # the pairwise check below stays at most 2,016 pairs a table
            raise BreakfastError(f"{src}: at most {MAX_ON_TABLE} objects and distractors on one table "
                                 f"('{tname}' has {len(items)})")
        for i, (name, fp) in enumerate(items):
            out = overhang(fp, t.size[0] / 2, t.size[1] / 2)
            if out > 0:
                raise BreakfastError(f"{src}: '{name}' sticks out {out * 100:.1f} cm over the edge of '{tname}'")
            for other, ofp in items[:i]:
                gap = separation(fp, ofp)
                if gap < MIN_GAP:
                    raise BreakfastError(f"{src}: '{other}' and '{name}' overlap on '{tname}' (their footprints "
                                         f"need {MIN_GAP * 1000:.0f} mm between them)")
            if name in scene.distractors and t.role == "dining":
                for sx, sy in t.slots:
                    if separation(fp, footprint("box", (SLOT_KEEP_OUT, SLOT_KEEP_OUT), sx, sy, 0.0)) < 0:
                        raise BreakfastError(f"{src}: distractor '{name}' stands on place slot ({sx}, {sy}) "
                                             f"of '{tname}'")


def _parse_table(raw, where) -> Table:
    if not isinstance(raw, dict) or not isinstance(raw.get("name"), str):
        raise BreakfastError(f"{where}: each table needs a name")
    where = f"{where} ({raw['name']})"
    known = {"name", "role", "center", "size", "yaw", "approach", "slots"}
    _unknown(raw, known, where)
    if raw.get("role") not in ROLES:
        raise BreakfastError(f"{where}: role must be one of {', '.join(ROLES)}")
    size = _nums(raw.get("size"), 3, "size", where)
    if not all(s > 0 for s in size):
        raise BreakfastError(f"{where}: size must be positive")
    raw_slots = raw.get("slots") or []
    if not isinstance(raw_slots, list) or len(raw_slots) > MAX_SLOTS:
        raise BreakfastError(f"{where}: slots must be a list of at most {MAX_SLOTS} [x, y] pairs")
    slots = tuple(_nums(s, 2, "each slot", where) for s in raw_slots)
    for sx, sy in slots:
        if abs(sx) > size[0] / 2 or abs(sy) > size[1] / 2:
            raise BreakfastError(f"{where}: slot ({sx}, {sy}) is off the table top")
    return Table(
        name=raw["name"],
        role=raw["role"],
        center=_nums(raw.get("center"), 2, "center", where),
        size=size,
        yaw=_yaw(raw, where),
        approach=_nums(raw.get("approach"), 3, "approach", where),
        slots=slots,
    )


def load_scene(path: Path | str | None = None, catalog: Catalog | None = None) -> Scene:
    """Load and validate a scene file; with a catalog, also check every object is known."""
    from breakfast_cli.house.resources import DEFAULT_SCENE

    path = Path(path) if path else DEFAULT_SCENE
    src = str(path)
    doc = check_schema(read_yaml(path, SCENE_LIMITS), src, "tables and objects")
    _unknown(doc, TOP_LEVEL, src)
    room = _nums(_mapping(doc, "room", src).get("size"), 2, "room.size", src)
    if not all(1.0 <= r <= MAX_ROOM_M for r in room):
        raise BreakfastError(f"{src}: room.size must be between 1 and {MAX_ROOM_M:g} m per side")
    start = _nums(_mapping(doc, "robot", src).get("start", [0, 0, 0]), 3, "robot.start", src, bound=100)
    raw_tables = doc.get("tables")
    if not isinstance(raw_tables, list) or not raw_tables:
        raise BreakfastError(f"{src}: 'tables' must be a non-empty list")
    if len(raw_tables) > MAX_TABLES:
        raise BreakfastError(f"{src}: at most {MAX_TABLES} tables (found {len(raw_tables)})")
    tables = {}
    for i, raw in enumerate(raw_tables):
        table = _parse_table(raw, f"{src}: table {i + 1}")
        if table.name in tables:
            raise BreakfastError(f"{src}: table '{table.name}' is defined twice")
        tables[table.name] = table
    dining = [t for t in tables.values() if t.role == "dining"]
    if len(dining) != 1:
        raise BreakfastError(f"{src}: exactly one table must have role dining (found {len(dining)})")
    if not dining[0].slots:
        raise BreakfastError(f"{src}: the dining table needs place slots")
    raw_objects = doc.get("objects")
    if not isinstance(raw_objects, dict):
        raise BreakfastError(f"{src}: 'objects' must map object names to {{table, at}}")
    objects = {}
    for name, raw in raw_objects.items():
        where = f"{src}: object '{name}'"
        if catalog is not None and name not in catalog:
            raise BreakfastError(f"{where} is not in the catalog{closest(str(name), catalog.names)}")
        if not isinstance(raw, dict) or not isinstance(raw.get("table"), str) or raw["table"] not in tables:
            raise BreakfastError(f"{where}: 'table' must name one of {', '.join(tables)}")
        _unknown(raw, PLACEMENT_FIELDS, where)
        at = _nums(raw.get("at"), 2, "at", where)
        _on_table(at, tables, raw, where)
        objects[name] = Placement(raw["table"], at, _yaw(raw, where))
    raw_distractors = doc.get("distractors") or []
    if not isinstance(raw_distractors, list):
        raise BreakfastError(f"{src}: 'distractors' must be a list of {{name, table, at, shape, size, colour}}")
    distractors: dict[str, Distractor] = {}
    for i, raw in enumerate(raw_distractors):
        d = _parse_distractor(raw, tables, f"{src}: distractor {i + 1}")
        if d.name in distractors or d.name in objects or (catalog is not None and d.name in catalog):
            raise BreakfastError(f"{src}: distractor '{d.name}' has the name of another object")
        distractors[d.name] = d
    from breakfast_cli.house.floor_obstacles import check_floor_obstacles, parse_floor_obstacles

    floor = parse_floor_obstacles(doc.get("floor_obstacles"), src, {*objects, *distractors, *tables})
    scene = Scene((room[0], room[1]), (start[0], start[1], start[2]), tables, objects, src, distractors, floor)
    check_floor_obstacles(scene)
    if catalog is not None:
        _check_layout(scene, catalog)
    return scene
