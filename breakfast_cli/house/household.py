"""The household a store belongs to: its object catalog and its scene (and its detector).

A store's memory names objects of one catalog, so the store remembers it.  The first
write to a store records ``household.json``:

    {"schema_version": 1,
     "catalog": {"path": "/home/me/mine.yaml", "sha256": "...", "copy": "catalog.yaml"},
     "scene":   {"path": ".../sim_scenes/household.yaml", "sha256": "...", "shipped": "household.yaml"}}

A catalog or scene of your own is copied into the store (``catalog.yaml``, ``scene.yaml``)
and the copy is what later commands read, so moving or editing the original cannot break
the store.  A shipped file is recorded by name and followed (an upgrade's new objects are
picked up).

Resolution, for the catalog: ``--catalog`` > ``$BREAKFAST_CATALOG`` > the store's > the
shipped one; a given catalog whose objects differ from the store's is an error that says how
to fix it (drop the option, or ``breakfast --catalog F household update``).

For the scene, ONE function, :func:`resolve_scene_path` (home, --scene, --household):
``--scene FILE`` > ``--household NAME`` (a shipped scene file) > ``$BREAKFAST_SCENE`` > the
store's > the shipped ``household.yaml``.  An explicit choice is "told otherwise": never a
mismatch error; the planner still refuses a breakfast whose objects the scene lacks, naming
them and the fix.

The perception model: a store's own (``<home>/perception/``, written by
``perception train``) when there is one, else the shipped one.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError, closest
from breakfast_cli.base.yamlio import SCHEMA_VERSION, check_keys, check_schema, read_bytes
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.resources import DATA_DIR, DEFAULT_CATALOG, DEFAULT_SCENE, HOUSEHOLDS, SCENES_DIR, is_file
from breakfast_cli.house.scene import load_scene

FILE = "household.json"
CATALOG_COPY = "catalog.yaml"
SCENE_COPY = "scene.yaml"
MODEL_SUBDIR = "perception"
ENV_CATALOG = "BREAKFAST_CATALOG"
ENV_SCENE = "BREAKFAST_SCENE"
FIX_DOC = "README: 'Your own household'"


def households() -> dict[str, Path]:
    """--household NAME -> a shipped scene file (resources.HOUSEHOLDS: tidy, cluttered)."""
    return dict(HOUSEHOLDS)


@dataclass(frozen=True)
class Choice:
    """A resolved file and how it was chosen."""

    path: Path
    how: str  # --catalog | $BREAKFAST_CATALOG | --scene | --household | $BREAKFAST_SCENE | store | shipped

    @property
    def explicit(self) -> bool:
        return self.how not in ("store", "shipped")


def _env(name: str) -> Path | None:
    value = os.environ.get(name, "")
    return Path(value) if value.strip() else None


def sha256(path: Path) -> str:
    return hashlib.sha256(read_bytes(path)).hexdigest()


def read_record(store) -> dict | None:
    """The store's household record, validated, or None (a new store, or one from before records)."""
    doc = store.read_json(FILE)
    if doc is None:
        return None
    source = str(store.path(FILE))
    check_schema(doc, source, "catalog and scene")
    check_keys(doc, source, ("schema_version", "catalog", "scene"))
    for key in ("catalog", "scene"):
        entry = doc.get(key)
        if entry is None:
            continue
        if not isinstance(entry, dict) or not isinstance(entry.get("path"), str):
            raise BreakfastError(f"{source}: '{key}' must be a mapping with a path")
        for ref in ("copy", "shipped"):
            if ref in entry and (not isinstance(entry[ref], str) or "/" in entry[ref] or "\\" in entry[ref]
                                 or entry[ref] in ("", ".", "..")):
                raise BreakfastError(f"{source}: '{key}.{ref}' must be a plain file name")
    return doc


def _recorded_path(store, record: dict | None, key: str) -> Path | None:
    entry = (record or {}).get(key)
    if not entry:
        return None
    if entry.get("copy"):
        return store.path(entry["copy"])
    if entry.get("shipped"):
        return (DATA_DIR if key == "catalog" else SCENES_DIR) / entry["shipped"]
    return None


def _fallback(store, record: dict | None, key: str, env_name: str, shipped: Path) -> Choice:
    """What a command uses when no option names its file: the environment variable, else the
    store's recorded one, else the shipped one.  Catalog and scene share this one chain."""
    env = _env(env_name)
    if env is not None:
        return Choice(env, f"${env_name}")
    recorded = _recorded_path(store, record, key) if store is not None else None
    if recorded is not None:
        return Choice(recorded, "store")
    return Choice(shipped, "shipped")


def resolve_catalog_path(store, record: dict | None, option: Path | None) -> Choice:
    if option is not None:
        return Choice(option, "--catalog")
    return _fallback(store, record, "catalog", ENV_CATALOG, DEFAULT_CATALOG)


def resolve_scene_path(store, record: dict | None, scene_option: Path | None, household_option: str | None) -> Choice:
    """The one place a command's scene is chosen (see the module docstring for the order)."""
    if scene_option is not None and household_option is not None:
        raise BreakfastError("give --household or --scene, not both")
    if scene_option is not None:
        return Choice(scene_option, "--scene")
    if household_option is not None:
        named = households()
        if household_option not in named:
            raise BreakfastError(f"unknown household '{household_option}' (choices: {', '.join(named)})"
                                 f"{closest(household_option, named)}")
        return Choice(named[household_option], "--household")
    return _fallback(store, record, "scene", ENV_SCENE, DEFAULT_SCENE)


def load_catalog_for(store, record: dict | None, option: Path | None):
    """The catalog a command uses: the store's unless told otherwise; a different one is an error."""
    choice = resolve_catalog_path(store, record, option)
    catalog = load_catalog(choice.path)
    if not choice.explicit or store is None:
        return catalog
    recorded = _recorded_path(store, record, "catalog")
    if recorded is None:
        return catalog
    stored = load_catalog(recorded)
    if stored.objects != catalog.objects:
        raise BreakfastError(_mismatch(store, record, stored, catalog, choice))
    return catalog


def _mismatch(store, record, stored, given, choice: Choice) -> str:
    added = [n for n in given.names if n not in stored]
    lacks = [n for n in stored.names if n not in given]
    diff = "; ".join(part for part in (
        f"adds {', '.join(added[:5])}" if added else "",
        f"lacks {', '.join(lacks[:5])}" if lacks else "",
    ) if part) or "the same names with other properties or order"
    flag = "--catalog" if choice.how == "--catalog" else f"${ENV_CATALOG}"
    return (f"{store.home} belongs to the catalog {record['catalog']['path']}; {flag} {choice.path} differs ({diff}): "
            f"leave {flag} out to use the store's, or record the new one with "
            f"`breakfast --home {store.home} --catalog {choice.path} household update`")


def make_record(catalog_choice: Choice, scene_choice: Choice) -> tuple[dict, dict[str, bytes]]:
    """The household record and the copies to write beside it (custom files only)."""
    record: dict = {"schema_version": SCHEMA_VERSION}
    copies: dict[str, bytes] = {}
    for key, choice, shipped_dir, copy in (("catalog", catalog_choice, DATA_DIR, CATALOG_COPY),
                                           ("scene", scene_choice, SCENES_DIR, SCENE_COPY)):
        data = read_bytes(choice.path)
        entry = {"path": str(choice.path.absolute()), "sha256": hashlib.sha256(data).hexdigest()}
        try:
            is_shipped = choice.path.resolve().parent == shipped_dir.resolve()
        except OSError:
            is_shipped = False
        if is_shipped:
            entry["shipped"] = choice.path.name
        else:
            entry["copy"] = copy
            copies[copy] = data
        record[key] = entry
    return record, copies


def write_record(store, record: dict, copies: dict[str, bytes]) -> None:
    """Copies first, then the record (inside the store's lock): a crash leaves no record
    pointing at a missing copy."""
    with store.locked():
        for name, data in copies.items():
            store.write_text(name, data.decode("utf-8"))
        store.write_json(FILE, record)


def store_model_dir(store) -> Path:
    return store.path(MODEL_SUBDIR)


def model_dir_of(store) -> Path | None:
    """The store's own perception model, when ``perception train`` has written one."""
    d = store_model_dir(store)
    return d if is_file(d / "model.json") else None


def load_scene_for(choice: Choice, catalog):
    """The chosen scene, checked against the catalog with an error that says what to do."""
    check_fits(choice, load_scene(choice.path).objects, catalog)
    return load_scene(choice.path, catalog)


def check_fits(choice: Choice, objects, catalog) -> None:
    """The household's objects (its scene's, or what its site's tables hold) are the catalog's,
    else an error that says what to do."""
    foreign = [n for n in objects if n not in catalog]
    if foreign:
        lacks = [n for n in catalog.names if n not in objects]
        shipped = choice.path.absolute().parent == SCENES_DIR
        what = "the shipped scene" if shipped else f"the scene ({choice.how})"
        has_no = f"has no {', '.join(lacks[:5])}{' and more' if len(lacks) > 5 else ''} of the catalog " \
                 f"{catalog.source} and " if lacks else ""
        raise BreakfastError(
            f"{what} {choice.path} is another household's: it {has_no}places {', '.join(foreign[:5])}"
            f"{' and more' if len(foreign) > 5 else ''}, which the catalog does not have; "
            f"give yours with --scene FILE or ${ENV_SCENE} ({FIX_DOC})")


def household_scene_path(name: str) -> Path:
    """The shipped household scene for `tidy` (sim_scenes/household.yaml) or `cluttered`
    (through resolve_scene_path: one mechanism, one error text)."""
    return resolve_scene_path(None, None, None, name).path
