"""Fast, safe YAML parsing with errors that name the file and the fault."""

from __future__ import annotations

from pathlib import Path

import yaml

from breakfast_cli.errors import BreakfastError

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
SCHEMA_VERSION = 1


def parse_yaml(text: str, source: str):
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise BreakfastError(f"{source}: not valid YAML{where}: {problem}") from None


def read_yaml(path: Path):
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise BreakfastError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise BreakfastError(f"{path}: cannot read ({exc.__class__.__name__})") from None
    return parse_yaml(text, str(path))


def dump_yaml(data) -> str:
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=100)


def check_schema(doc, source: str, kind: str) -> dict:
    """A top-level mapping whose schema_version this code can read."""
    if not isinstance(doc, dict):
        raise BreakfastError(f"{source}: expected a mapping with {kind}, got {type(doc).__name__}")
    version = doc.get("schema_version", SCHEMA_VERSION)
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise BreakfastError(f"{source}: schema_version must be a positive integer")
    if version > SCHEMA_VERSION:
        raise BreakfastError(
            f"{source}: written by a newer breakfast-cli (schema {version} > {SCHEMA_VERSION}); upgrade to read it"
        )
    return doc
