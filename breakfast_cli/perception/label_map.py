"""--label-map: which of a stock detector's classes are which catalog objects.

    lm = load_label_map("coco", catalog)           # the built-in map for COCO's names
    lm = load_label_map("my_map.yaml", catalog)     # YAML: detector class -> catalog name
    lm.check_names(classes, names_path)             # against the detector's names file
    lm.mapping["cup"] -> "cup"

A detector trained on other classes (COCO's 80) reports only the classes of the map, under
their catalog names; every other class is dropped.  The map's catalog names are checked
against the catalog (a misspelt one is an error, not a class silently never seen).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError, closest

# COCO's names (the stock coco.names of Darknet and ultralytics) for what a breakfast table
# holds, 1:1 onto the shipped catalog's names.  A catalog of your own without one of them just
# drops that class; a map file of your own can add more (e.g. "wine glass: glass").
COCO = {"cup": "cup", "bowl": "bowl", "spoon": "spoon", "knife": "knife", "fork": "fork",
        "banana": "banana", "apple": "apple", "orange": "orange"}
BUILTIN = {"coco": COCO}


@dataclass(frozen=True)
class LabelMap:
    mapping: dict[str, str]  # detector class -> catalog name
    source: str  # "coco" or the file's path
    builtin: bool

    def check_names(self, classes: list[str], names_path) -> None:
        """A file's classes must all be in the detector's names file (a typo would drop a class
        silently); the built-in map needs at least one of them there."""
        present = set(classes)
        missing = [k for k in self.mapping if k not in present]
        if self.builtin:
            if len(missing) == len(self.mapping):
                raise BreakfastError(f"--label-map {self.source}: none of its classes ({', '.join(self.mapping)}) "
                                     f"is in the names file {names_path}")
        elif missing:
            raise BreakfastError(f"--label-map {self.source}: class '{missing[0]}' is not in the names file "
                                 f"{names_path}{closest(missing[0], classes)}")


def load_label_map(spec: str, catalog) -> LabelMap:
    """The built-in map named `spec` or a YAML mapping file, checked against the catalog."""
    if spec in BUILTIN:
        mapping = {k: v for k, v in BUILTIN[spec].items() if v in catalog}
        if not mapping:
            raise BreakfastError(f"--label-map {spec}: the catalog {catalog.source} has none of its objects "
                                 f"({', '.join(BUILTIN[spec].values())})")
        return LabelMap(mapping, spec, True)
    from breakfast_cli.base.yamlio import read_yaml
    from breakfast_cli.house.resources import is_file

    path = Path(spec)
    if not is_file(path):
        raise BreakfastError(f"--label-map: no such file {spec} (or give a built-in map: {', '.join(BUILTIN)})")
    try:
        doc = read_yaml(path)
    except BreakfastError as exc:  # PATH: the fault, said as this option's
        raise BreakfastError(f"--label-map {exc}") from None
    shape = f"--label-map {path}: expected a mapping of detector class: catalog name"
    if not isinstance(doc, dict) or not doc:
        raise BreakfastError(f"{shape}, got {'nothing' if not doc else type(doc).__name__}")
    for key, value in doc.items():
        if not isinstance(key, str) or not isinstance(value, str) or not key.strip() or not value.strip():
            raise BreakfastError(f"{shape}; '{str(key)[:40]}: {str(value)[:40]}' is not two names")
    mapping = {k.strip(): v.strip() for k, v in doc.items()}
    for value in mapping.values():
        if value not in catalog:
            raise BreakfastError(f"--label-map {path}: '{value[:40]}' is not in the catalog {catalog.source}"
                                 f"{closest(value, catalog.names)}")
    return LabelMap(mapping, str(path), False)
