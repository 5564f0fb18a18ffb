"""Episodic memory: the breakfasts the user taught (paper, "Episodic Memory").

Stored as ``memory.yaml`` in the home: a schema version and a list of
``{name, items, source, taught_at, origin}``.  Items are kept in catalog order; the
object LV is encode(items), so the file stays readable and lossless.  ``origin``
says who proposed the breakfast: ``taught`` (the user) or ``surprise`` (the
robot created it and the user accepted it); files written before it existed
have none, and their breakfasts read as taught (same schema version: the key is
optional, so older versions of the tool still read newer files).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from datetime import datetime, timezone

from breakfast_cli.base.errors import BreakfastError, closest, twice
from breakfast_cli.base.limits import MAX_BREAKFASTS
from breakfast_cli.base.yamlio import (
    BREAKFASTS_LIMITS, SCHEMA_VERSION, check_keys, check_schema, dump_yaml, parse_yaml,
)
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.memory.store import Store

FILE = "memory.yaml"
SOURCES = ("items", "preset", "sim", "image", "surprise")
ORIGINS = ("taught", "surprise")
_BAD_NAME = re.compile(r"[/\\\x00-\x1f]")
MAX_NAME = 80


@dataclass(frozen=True)
class Breakfast:
    name: str
    items: tuple[str, ...]
    source: str = "items"
    taught_at: str = field(default="", compare=False)
    origin: str = "taught"  # who proposed it: the user (taught) or the robot (an accepted surprise)

    def to_json(self) -> dict:
        return {"name": self.name, "items": list(self.items)}


def _invisible(name: str) -> bool:
    """Characters a name must not hold: control (Cc: DEL, NEL), format (Cf: an RTL override, a
    zero-width joiner), line and paragraph separators (Zl, Zp), and surrogates (Cs: the bytes of an
    argument that was not UTF-8, as Python hands them over)."""
    import unicodedata

    return any(unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp") for c in name)


def check_name(name) -> str:
    if not isinstance(name, str) or not name.strip():
        raise BreakfastError("a breakfast name must not be empty")
    if name != name.strip():
        raise BreakfastError(f"breakfast name {name!r} has leading or trailing spaces")
    if _BAD_NAME.search(name) or name in (".", "..") or _invisible(name):
        from breakfast_cli.base.text import one_line

        raise BreakfastError(f"breakfast name '{one_line(name)}' must not contain path separators, control or "
                             "format characters, or bytes that are not UTF-8")
    if len(name) > MAX_NAME:
        raise BreakfastError(f"breakfast name is longer than {MAX_NAME} characters")
    return name


def make_breakfast(name, items, catalog: Catalog, source: str = "items", origin: str = "taught") -> Breakfast:
    """A validated breakfast: a good name, known items, at least one food."""
    check_name(name)
    canon = catalog.canonical(items)
    if not any(catalog.get(i).is_food for i in canon):
        raise BreakfastError(f"'{name}' has no food: a breakfast needs at least one food item")
    now = datetime.now(timezone.utc).isoformat(timespec="seconds")
    return Breakfast(name, canon, source, now, check_origin(origin))


def check_origin(origin) -> str:
    if origin not in ORIGINS:
        raise BreakfastError(f"origin must be one of {', '.join(ORIGINS)} (got {origin!r})")
    return origin


def parse_memory(text: str | None, source: str, catalog: Catalog) -> list[Breakfast]:
    if text is None:
        return []
    doc = check_schema(parse_yaml(text, source, BREAKFASTS_LIMITS), source, "breakfasts")
    check_keys(doc, source, ("schema_version", "breakfasts"))  # `breakfast:` must not read as an empty memory
    raw = doc.get("breakfasts", [])
    if not isinstance(raw, list):
        raise BreakfastError(f"{source}: 'breakfasts' must be a list")
    if len(raw) > MAX_BREAKFASTS:
        raise BreakfastError(f"{source}: at most {MAX_BREAKFASTS} breakfasts (found {len(raw)})")
    out, names = [], set()
    for i, entry in enumerate(raw):
        where = f"{source}: breakfast {i + 1}"
        if not isinstance(entry, dict) or not isinstance(entry.get("items"), list):
            raise BreakfastError(f"{where}: each breakfast needs a name and a list of items")
        try:
            name = check_name(entry.get("name"))
            items = catalog.canonical(entry["items"])
            origin = check_origin(entry.get("origin", "taught"))
        except BreakfastError as exc:
            raise BreakfastError(f"{where}: {exc}") from None
        if name in names:
            raise BreakfastError(f"{where}: name '{name}' appears twice")
        names.add(name)
        src = entry.get("source", "items")
        out.append(Breakfast(name, items, src if src in SOURCES else "items", str(entry.get("taught_at", "")), origin))
    return out


def load(store: Store, catalog: Catalog) -> list[Breakfast]:
    from breakfast_cli.base.yamlio import BREAKFASTS_LIMITS

    return parse_memory(store.read_text(FILE, BREAKFASTS_LIMITS), str(store.path(FILE)), catalog)


def _save(store: Store, breakfasts: list[Breakfast]) -> None:
    doc = {
        "schema_version": SCHEMA_VERSION,
        "breakfasts": [
            {"name": b.name, "items": list(b.items), "source": b.source, "taught_at": b.taught_at, "origin": b.origin}
            for b in breakfasts
        ],
    }
    store.write_text(FILE, dump_yaml(doc))


def find(breakfasts: list[Breakfast], name: str) -> Breakfast:
    for b in breakfasts:
        if b.name == name:
            return b
    hint = closest(name, [b.name for b in breakfasts])
    raise BreakfastError(f"no breakfast named '{name}' in memory{hint}")


def teach(store: Store, catalog: Catalog, new: list[Breakfast], replace: bool = False) -> list[Breakfast]:
    """Add breakfasts to memory, all or none.  Returns the memory after."""
    names = [b.name for b in new]
    doubled = twice(names)
    if doubled:
        raise BreakfastError(f"name(s) given twice: {', '.join(doubled[:10])}")
    with store.locked():
        memory = load(store, catalog)
        by_name = {b.name: i for i, b in enumerate(memory)}
        for b in new:
            if b.name in by_name:
                if not replace:
                    raise BreakfastError(f"'{b.name}' is already taught; pass --replace to overwrite it")
                memory[by_name[b.name]] = b
            else:
                by_name[b.name] = len(memory)
                memory.append(b)
        if len(memory) > MAX_BREAKFASTS:
            raise BreakfastError(f"memory would hold {len(memory)} breakfasts; at most {MAX_BREAKFASTS}")
        seen: dict[tuple[str, ...], str] = {}
        for b in memory:
            if b.items in seen:
                raise BreakfastError(f"'{b.name}' has the same items as '{seen[b.items]}'")
            seen[b.items] = b.name
        _save(store, memory)
    return memory


def forget(store: Store, catalog: Catalog, name: str) -> Breakfast:
    with store.locked():
        memory = load(store, catalog)
        gone = find(memory, name)
        _save(store, [b for b in memory if b.name != name])
    return gone


def load_preset(path, catalog: Catalog) -> list[Breakfast]:
    """Breakfasts from a preset file (same format as memory.yaml)."""
    from breakfast_cli.base.yamlio import read_yaml

    doc = check_schema(read_yaml(path, BREAKFASTS_LIMITS), str(path), "breakfasts")
    raw = doc.get("breakfasts")
    if not isinstance(raw, list) or not raw:
        raise BreakfastError(f"{path}: 'breakfasts' must be a non-empty list")
    if len(raw) > MAX_BREAKFASTS:
        raise BreakfastError(f"{path}: at most {MAX_BREAKFASTS} breakfasts (found {len(raw)})")
    out = []
    for i, entry in enumerate(raw):
        if not isinstance(entry, dict) or not isinstance(entry.get("items"), list):
            raise BreakfastError(f"{path}: breakfast {i + 1} needs a name and a list of items")
        try:  # an exported accepted surprise keeps its origin
            out.append(make_breakfast(entry.get("name"), entry["items"], catalog, "preset", entry.get("origin", "taught")))
        except BreakfastError as exc:
            raise BreakfastError(f"{path}: breakfast {i + 1}: {exc}") from None
    return out
