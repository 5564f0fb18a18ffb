"""A site: what a Fetch owner gives the robot about the home, and all its mind starts with.

    site = load_site(Path("sites/tidy"))     # map.yaml + map.pgm (map_server's format), tables.yaml
    write_site(site, Path("out"))            # the same files back (atomic, one by one)
    scene = site.mind_scene()                # the house as the mind works with it (house.scene.Scene)
    site.occupancy()                         # (bool [i along x, j along y], origin xy, resolution)

The map is map_server's pair: a PGM image (0 occupied, 254 free, 205 unknown; row 0 at the top)
and a YAML of `image`, `resolution`, `origin` [x, y, yaw], `negate`, `occupied_thresh`,
`free_thresh`, as gmapping's map_saver writes them.  The tables are marked on that map by a
person: name, role, an approximate centre, size and yaw, the approximate height of the top,
the pose where the robot works at it, the dining slots (in the table's own frame), and what is
kept on it (`holds`, no positions: the robot looks for things).  The marking error the person
made is stated in the file (`marking_error`).  Nothing here is read from a scene file: a site is
made once (breakfast_cli.world.survey for the shipped households, or by the owner) and travels
alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError

FREE, OCCUPIED, UNKNOWN = 254, 0, 205
MAX_CELLS = 4_000_000  # a 100 m x 100 m floor at 5 cm: far beyond a home
MAX_TABLES = 32
SITES_SUBDIR = "sites"  # <store>/sites/<household>/: the store's site for its household



@dataclass(frozen=True)
class MarkedTable:
    name: str
    role: str
    center: tuple[float, float]
    size: tuple[float, float, float]  # x extent, y extent, approximate height of the top (m)
    yaw: float
    approach: tuple[float, float, float]
    slots: tuple[tuple[float, float], ...] = ()
    holds: tuple[str, ...] = ()


@dataclass(frozen=True)
class Site:
    image: np.ndarray  # uint8 [rows, cols] as in the PGM (row 0 at the top)
    resolution: float
    origin: tuple[float, float, float]
    tables: dict[str, MarkedTable]
    dock: tuple[float, float, float]
    source: str
    map_source: str = "owner"  # how the map was made ("floor plan", "gmapping", ...)
    marking_error: dict = field(default_factory=dict)  # the person's marking error, as stated

    def occupancy(self):
        """(occupied bool [i along x, j along y], origin (x, y), resolution); unknown counts as occupied."""
        occ = np.flipud(self.image).T < (FREE + UNKNOWN) // 2 + 1
        return np.ascontiguousarray(occ), (self.origin[0], self.origin[1]), self.resolution

    def room(self) -> tuple[float, float]:
        """The free floor's extent about the map frame's origin (the room a floor plan draws)."""
        occ, (ox, oy), res = self.occupancy()
        free = np.argwhere(~occ)
        if not len(free):
            raise BreakfastError(f"{self.source}: the map has no free cell")
        lo, hi = free.min(axis=0), free.max(axis=0) + 1
        x0, x1 = ox + lo[0] * res, ox + hi[0] * res
        y0, y1 = oy + lo[1] * res, oy + hi[1] * res
        return (round(float(2 * max(abs(x0), abs(x1))), 6), round(float(2 * max(abs(y0), abs(y1))), 6))

    def mind_scene(self):
        """The house as the mind plans in it: the marked tables, the room the map's free floor
        spans, and what each table holds (no positions), as a house.scene.Scene."""
        from breakfast_cli.house.scene import Placement, Scene, Table

        tables = {t.name: Table(t.name, t.role, t.center, t.size, t.yaw, t.approach, t.slots)
                  for t in self.tables.values()}
        objects = {item: Placement(t.name, (0.0, 0.0)) for t in self.tables.values() for item in t.holds}
        return Scene(self.room(), self.dock, tables, objects, f"site:{self.source}")


# -- files ---------------------------------------------------------------------------------------
def _pgm(data: bytes, path) -> np.ndarray:
    parts, pos = [], 0
    while len(parts) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while pos < len(data) and data[pos:pos + 1] != b"\n":
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        if start == pos:
            raise BreakfastError(f"{path}: not a binary PGM (P5) image")
        parts.append(data[start:pos])
    if parts[0] != b"P5":
        raise BreakfastError(f"{path}: not a binary PGM (P5) image")
    try:
        w, h, maxval = (int(v) for v in parts[1:])
    except ValueError:
        raise BreakfastError(f"{path}: a PGM header with a non-number size") from None
    if not (0 < w * h <= MAX_CELLS) or maxval != 255:
        raise BreakfastError(f"{path}: a {w}x{h} PGM of max {maxval} (at most {MAX_CELLS} cells of 8 bits)")
    body = data[pos + 1:pos + 1 + w * h]
    if len(body) != w * h:
        raise BreakfastError(f"{path}: the PGM is cut short")
    return np.frombuffer(body, np.uint8).reshape(h, w).copy()


def _nums(v, n, what, where):
    if not isinstance(v, (list, tuple)) or len(v) != n or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and abs(x) < 1000 for x in v):
        raise BreakfastError(f"{where}: {what} must be a list of {n} finite numbers")
    return tuple(float(x) for x in v)


def load_site(root: Path) -> Site:
    """Read a site directory; a one-line BreakfastError naming the file and the fault."""
    from breakfast_cli.base.yamlio import read_bytes, read_yaml

    root = Path(root)
    if not root.is_dir():
        raise BreakfastError(f"{root}: no such site directory (it holds map.yaml, its PGM and tables.yaml)")
    meta = read_yaml(root / "map.yaml")
    image = Path(str(meta.get("image", ""))) if isinstance(meta, dict) else Path("")
    if image.is_absolute() or ".." in image.parts or not image.name:
        raise BreakfastError(f"{root / 'map.yaml'}: image must name a file beside it")
    files = {"map.yaml": read_bytes(root / "map.yaml"), "tables.yaml": read_bytes(root / "tables.yaml"),
             image.name: read_bytes(root / image)}
    return parse_site(files, root)


def parse_site(files: dict[str, bytes], root) -> Site:
    """A site from its files' bytes (as site_files gives them, or as read from a directory)."""
    from breakfast_cli.base.yamlio import parse_yaml

    root = Path(str(root))
    where = root / "map.yaml"
    meta = parse_yaml(files["map.yaml"].decode("utf-8", "replace"), str(where))
    if not isinstance(meta, dict) or not {"image", "resolution", "origin"} <= set(meta):
        raise BreakfastError(f"{where}: a map_server map needs image, resolution and origin")
    res = meta["resolution"]
    if isinstance(res, bool) or not isinstance(res, (int, float)) or not (0.005 <= res <= 0.5):
        raise BreakfastError(f"{where}: resolution must be a number of metres a cell, 0.005 to 0.5")
    origin = _nums(meta["origin"], 3, "origin", where)
    if origin[2] != 0.0:
        raise BreakfastError(f"{where}: a rotated map (origin yaw {origin[2]}) is not supported")
    name = Path(str(meta["image"])).name
    if name not in files:
        raise BreakfastError(f"{where}: its image {meta['image']} is not beside it")
    img = _pgm(files[name], root / name)
    if int(meta.get("negate", 0)):
        img = 255 - img
    where = root / "tables.yaml"
    doc = parse_yaml(files["tables.yaml"].decode("utf-8", "replace"), str(where))
    if not isinstance(doc, dict) or not isinstance(doc.get("tables"), list) or not doc["tables"]:
        raise BreakfastError(f"{where}: 'tables' must be a non-empty list")
    if len(doc["tables"]) > MAX_TABLES:
        raise BreakfastError(f"{where}: at most {MAX_TABLES} tables")
    tables = {}
    for k, raw in enumerate(doc["tables"]):
        w = f"{where}: tables[{k}]"
        if not isinstance(raw, dict) or not isinstance(raw.get("name"), str) or not isinstance(raw.get("role"), str):
            raise BreakfastError(f"{w}: a table needs a name and a role")
        slots = raw.get("slots") or []
        holds = raw.get("holds") or []
        if not isinstance(slots, list) or not isinstance(holds, list) or not all(isinstance(h, str) for h in holds):
            raise BreakfastError(f"{w}: slots must be a list of [x, y] and holds a list of names")
        tables[raw["name"]] = MarkedTable(raw["name"], raw["role"], _nums(raw.get("center"), 2, "center", w),
                                          _nums(raw.get("size"), 3, "size", w), _nums([raw.get("yaw", 0.0)], 1,
                                                                                      "yaw", w)[0],
                                          _nums(raw.get("approach"), 3, "approach", w),
                                          tuple(_nums(s, 2, "a slot", w) for s in slots), tuple(holds))
    if sum(t.role == "dining" for t in tables.values()) != 1:
        raise BreakfastError(f"{where}: exactly one table must have the role 'dining'")
    dock = _nums(doc.get("dock"), 3, "dock", where)
    err = doc.get("marking_error") or {}
    return Site(img, float(res), origin, tables, dock, str(root), str(meta.get("source", "owner")),
                dict(err) if isinstance(err, dict) else {})


def _pgm_bytes(img: np.ndarray) -> bytes:
    h, w = img.shape
    return b"P5\n# breakfast-cli site map\n%d %d\n255\n" % (w, h) + np.ascontiguousarray(img, np.uint8).tobytes()


def site_files(site: Site, note: str = "") -> dict[str, bytes]:
    """The site's files by name: map.pgm, map.yaml, tables.yaml."""
    import yaml

    meta = {"image": "map.pgm", "resolution": site.resolution, "origin": list(site.origin), "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196, "source": site.map_source}
    tables = []
    for t in site.tables.values():
        doc = {"name": t.name, "role": t.role, "center": [round(v, 4) for v in t.center],
               "size": [round(v, 4) for v in t.size], "yaw": round(t.yaw, 5),
               "approach": [round(v, 4) for v in t.approach]}
        if t.slots:
            doc["slots"] = [[round(v, 4) for v in s] for s in t.slots]
        if t.holds:
            doc["holds"] = list(t.holds)
        tables.append(doc)
    head = "".join(f"# {line}\n" for line in note.splitlines()) if note else ""
    body = yaml.safe_dump({"marking_error": site.marking_error, "dock": [round(v, 4) for v in site.dock],
                           "tables": tables}, sort_keys=False)
    return {"map.pgm": _pgm_bytes(site.image), "map.yaml": yaml.safe_dump(meta, sort_keys=False).encode(),
            "tables.yaml": (head + body).encode()}


def shipped_site_dir(scene_source) -> Path:
    """Where the shipped site of a household lives (sim_scenes/sites/<name>/), for a scene file's path."""
    from breakfast_cli.house.resources import SCENES_DIR, household_label

    return SCENES_DIR / "sites" / household_label(scene_source)


def shipped_site(scene_source) -> Site | None:
    """The shipped household's site, or None for a scene file that has none."""
    root = shipped_site_dir(scene_source)
    return load_site(root) if (root / "map.yaml").is_file() else None


def write_site(site: Site, root: Path, note: str = "") -> None:
    write_site_files(site_files(site, note), root)


def read_site_files(root: Path) -> dict[str, bytes]:
    """A site directory's files as they are (map.yaml, its image, tables.yaml), after load_site
    has read them without a fault."""
    from breakfast_cli.base.yamlio import read_bytes, read_yaml

    root = Path(root)
    load_site(root)
    image = Path(str(read_yaml(root / "map.yaml")["image"])).name
    return {name: read_bytes(root / name) for name in (image, "tables.yaml", "map.yaml")}


def write_site_files(files: dict[str, bytes], root: Path, durable: bool = True) -> None:
    """Each file atomically, map.yaml last: a directory without it is no site (a crash halfway
    leaves the old site or none, never half of one)."""
    from breakfast_cli.base.outputs import write_file

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    for name in sorted(files, key=lambda n: n == "map.yaml"):
        write_file(root / name, files[name], durable=durable)
