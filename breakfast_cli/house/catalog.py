"""The object catalog: every household object, in the fixed order of the LV dimensions."""

from __future__ import annotations

import math

import re
from dataclasses import dataclass
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError, closest, twice
from breakfast_cli.base.limits import MAX_OBJECTS
from breakfast_cli.base.yamlio import CATALOG_LIMITS, check_keys, check_schema, read_yaml

KINDS = ("food", "utensil")
SHAPES = ("box", "cylinder", "sphere", "capsule", "hollow_cylinder")
_FIELDS = {"name", "kind", "graspable", "shape", "size", "colour", "mass"}
_OPTIONAL = {"label"}
LABEL_STYLES = ("band", "panel", "wrap")  # where the label sits on the sides
PATTERNS = ("plain", "stripes", "checks", "dots", "waves", "speckle")  # printed on the label
LABEL_SHAPES = ("box", "cylinder")  # shapes a label can be printed on
_LABEL_FIELDS = {"colour", "style", "ink", "pattern", "lid", "text"}
_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


@dataclass(frozen=True)
class Label:
    """A printed label, the source of the object's procedural texture (sim/textures.py).

    Everything not given here (where the name and the small print go, the logo, the band's
    exact height) follows deterministically from a hash of the object's entry.
    """

    colour: tuple[float, float, float]  # the label's ground colour, RGB 0..1
    style: str = "band"  # band: a band all round; panel: the two widest faces; wrap: the whole side
    ink: tuple[float, float, float] | None = None  # print colour (default: black or white, by contrast)
    pattern: str = "plain"
    lid: tuple[float, float, float] | None = None  # a cap or lid on top, RGB (default: none)
    text: bool = True  # the name and rows of small print


@dataclass(frozen=True)
class CatalogObject:
    name: str
    kind: str  # food | utensil
    graspable: bool
    shape: str
    size: tuple[float, float, float]  # bounding-box extents, metres
    colour: tuple[float, float, float]  # RGB 0..1
    mass: float  # kg
    label: Label | None = None  # optional print; without it the object is its flat colour

    @property
    def is_food(self) -> bool:
        return self.kind == "food"


@dataclass(frozen=True)
class Catalog:
    objects: tuple[CatalogObject, ...]
    source: str = "<built-in>"

    def __post_init__(self):
        object.__setattr__(self, "_index", {o.name: i for i, o in enumerate(self.objects)})

    @property
    def names(self) -> list[str]:
        return [o.name for o in self.objects]

    @property
    def foods(self) -> list[str]:
        return [o.name for o in self.objects if o.kind == "food"]

    @property
    def utensils(self) -> list[str]:
        return [o.name for o in self.objects if o.kind == "utensil"]

    def __len__(self) -> int:
        return len(self.objects)

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        return self._index[name]

    def get(self, name: str) -> CatalogObject:
        if name not in self._index:
            raise BreakfastError(f"unknown object '{name}'{closest(name, self.names)}")
        return self.objects[self._index[name]]

    def lookalikes(self, name: str, size_tol: float = 0.01, colour_tol: float = 0.2) -> list[str]:
        """Objects of the same shape, within `size_tol` metres per dimension the same size and
        within `colour_tol` (RGB distance, 0-1 units) the same colour (milk and juice, honey
        and jam): what a detector may take for one another."""
        obj = self.get(name)
        return [o.name for o in self.objects if o.name != name and o.shape == obj.shape
                and all(abs(a - b) <= size_tol for a, b in zip(o.size, obj.size))
                and math.dist(o.colour, obj.colour) <= colour_tol]

    def canonical(self, items) -> tuple[str, ...]:
        """Validated items in catalog order: known, at least one, none twice."""
        items = [str(i).strip() for i in items]
        if not items or items == [""]:
            raise BreakfastError("empty item list: name at least one object")
        seen = set()
        for item in items:
            if not item:
                raise BreakfastError("empty item name in the list (check for doubled commas)")
            if item not in self._index:
                raise BreakfastError(f"unknown object '{item}'{closest(item, self.names)}")
            if item in seen:
                raise BreakfastError(f"'{item}' is listed twice")
            seen.add(item)
        return tuple(sorted(seen, key=self._index.__getitem__))


def _number_list(value, n, what, where):
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise BreakfastError(f"{where}: {what} must be a list of {n} numbers")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise BreakfastError(f"{where}: {what} must be a list of {n} numbers")
        out.append(float(v))
    return tuple(out)


def _parse_object(raw, where: str) -> CatalogObject:
    if not isinstance(raw, dict):
        raise BreakfastError(f"{where}: each object must be a mapping")
    missing = _FIELDS - raw.keys()
    if missing:
        raise BreakfastError(f"{where}: missing field(s) {', '.join(sorted(missing))}")
    check_keys(raw, where, sorted(_FIELDS) + sorted(_OPTIONAL), "field")
    name = raw["name"]
    if not isinstance(name, str) or not _NAME.match(name):
        raise BreakfastError(f"{where}: name {name!r} must be lower-case letters, digits and _")
    where = f"{where} ({name})"
    if raw["kind"] not in KINDS:
        raise BreakfastError(f"{where}: kind must be one of {', '.join(KINDS)}")
    if not isinstance(raw["graspable"], bool):
        raise BreakfastError(f"{where}: graspable must be true or false")
    if raw["shape"] not in SHAPES:
        raise BreakfastError(f"{where}: shape must be one of {', '.join(SHAPES)}")
    size = _number_list(raw["size"], 3, "size", where)
    if not all(0.0 < s <= 2.0 for s in size):
        raise BreakfastError(f"{where}: size must be in metres, each in (0, 2]")
    colour = _number_list(raw["colour"], 3, "colour", where)
    if not all(0.0 <= c <= 1.0 for c in colour):
        raise BreakfastError(f"{where}: colour must be RGB values in 0..1")
    mass = raw["mass"]
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not 0 < mass <= 50:
        raise BreakfastError(f"{where}: mass must be in kg, in (0, 50]")
    label = parse_label(raw["label"], raw["shape"], where) if raw.get("label") is not None else None
    return CatalogObject(name, raw["kind"], raw["graspable"], raw["shape"], size, colour, float(mass), label)


def _rgb(value, what, where):
    rgb = _number_list(value, 3, what, where)
    if not all(0.0 <= c <= 1.0 for c in rgb):
        raise BreakfastError(f"{where}: {what} must be RGB values in 0..1")
    return rgb


def parse_label(raw, shape: str, where: str) -> Label:
    """A validated `label:` mapping (shared by catalog objects and scene distractors)."""
    if not isinstance(raw, dict):
        raise BreakfastError(f"{where}: label must be a mapping with at least a colour")
    check_keys(raw, where, sorted(_LABEL_FIELDS), "label field")
    if shape not in LABEL_SHAPES:
        raise BreakfastError(f"{where}: a label can be printed on shape {' or '.join(LABEL_SHAPES)}, not {shape}")
    if "colour" not in raw:
        raise BreakfastError(f"{where}: label needs a colour")
    style = raw.get("style", "band")
    if style not in LABEL_STYLES:
        raise BreakfastError(f"{where}: label style must be one of {', '.join(LABEL_STYLES)}")
    pattern = raw.get("pattern", "plain")
    if pattern not in PATTERNS:
        raise BreakfastError(f"{where}: label pattern must be one of {', '.join(PATTERNS)}")
    text = raw.get("text", True)
    if not isinstance(text, bool):
        raise BreakfastError(f"{where}: label text must be true or false")
    ink = _rgb(raw["ink"], "label ink", where) if raw.get("ink") is not None else None
    lid = _rgb(raw["lid"], "label lid", where) if raw.get("lid") is not None else None
    return Label(_rgb(raw["colour"], "label colour", where), style, ink, pattern, lid, text)


def load_catalog(path: Path | str | None = None) -> Catalog:
    """Load and strictly validate a catalog file (default: the shipped one)."""
    from breakfast_cli.house.resources import DEFAULT_CATALOG

    path = Path(path) if path else DEFAULT_CATALOG
    doc = check_schema(read_yaml(path, CATALOG_LIMITS), str(path), "objects")
    check_keys(doc, str(path), ("schema_version", "objects"))
    raw_objects = doc.get("objects")
    if not isinstance(raw_objects, list) or not raw_objects:
        raise BreakfastError(f"{path}: 'objects' must be a non-empty list")
    if len(raw_objects) > MAX_OBJECTS:
        raise BreakfastError(f"{path}: at most {MAX_OBJECTS} objects (found {len(raw_objects)})")
    objects = [_parse_object(raw, f"{path}: object {i + 1}") for i, raw in enumerate(raw_objects)]
    names = [o.name for o in objects]
    dupes = twice(names)
    if dupes:
        raise BreakfastError(f"{path}: object(s) listed twice: {', '.join(dupes)}")
    if not any(o.kind == "food" for o in objects):
        raise BreakfastError(f"{path}: the catalog needs at least one food")
    return Catalog(tuple(objects), str(path))
