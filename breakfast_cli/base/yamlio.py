"""The one reader for every YAML and JSON file the tool reads, with limits.

Every file kind (the store's memory.yaml and stm.json, presets, the catalog, the
scene, camera files, the perception model's metadata, and whatever comes next:
calibration files, shard manifests) goes through :func:`read_doc` (or
:func:`read_yaml` / :func:`read_json` / :func:`parse_yaml` / :func:`parse_json`),
so each gets the same guarantees:

* **size**: a regular file of at most ``Limits.max_bytes`` (a FIFO, a device or a
  directory where a file should be is refused before it is opened for reading,
  so it cannot block);
* **nesting depth**: at most ``Limits.max_depth`` levels of lists and mappings,
  checked on the YAML *event stream* before anything is built (PyYAML's C
  composer recurses once per level: 50,000 levels overflow the C stack), and
  for JSON as the decoder's recursion error plus an iterative walk;
* **alias expansion**: the nodes a YAML document stands for once every alias
  is expanded are counted from the events (an anchor's size is known when it
  ends), and a document over ``Limits.max_nodes`` is refused before it is
  built, so a "billion laughs" file fails in milliseconds instead of hanging
  whatever walks it; an alias to an unfinished anchor (a recursive document)
  is refused too;
* **values**: integers over Python's digit limit, NaN and Infinity in JSON are
  refused;
* **errors**: one line, ``PATH: the fault``, raised as BreakfastError.

New file kinds call ``read_doc(path)`` (or pass their own ``Limits``); nothing
else in the package calls ``yaml.load`` or ``json.loads`` on file contents.
"""

from __future__ import annotations

import json
import os
import stat
from dataclasses import dataclass
from pathlib import Path

import yaml

from breakfast_cli.base.errors import BreakfastError

_Loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_Dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Limits:
    """Bounds on one document.  The defaults fit every shipped and stored file with a
    wide margin: paper-7 is 1 KiB, 6 levels deep, ~100 nodes; a store of 10,000
    breakfasts is ~1 MiB and ~100,000 nodes; an STM log of a century of days is ~6 MiB."""

    max_bytes: int = 16 * 2**20
    max_depth: int = 64
    max_nodes: int = 2_000_000  # after alias expansion


DEFAULT_LIMITS = Limits()
# The STM log grows by a day per breakfast and is parsed by the C JSON decoder: room for more.
STORE_LOG_LIMITS = Limits(max_bytes=64 * 2**20)
# YAML the tool reads per kind: PyYAML builds a document at about 1-2 us a byte, so each kind gets
# the size its largest sensible file needs (bench/bench_load.py times the largest of each):
CATALOG_LIMITS = Limits(max_bytes=2**20)  # 4,096 objects of ~150 bytes fit (the shipped catalog: 6 kB)
SCENE_LIMITS = Limits(max_bytes=2**20)  # 32 tables of 64 slots and their distractors (shipped: 6 kB)
BREAKFASTS_LIMITS = Limits(max_bytes=4 * 2**20)  # memory.yaml and presets: 10,000 breakfasts (paper-7: 1 kB)


def _size_text(n: int) -> str:
    return f"{n // 2**20} MiB" if n >= 2**20 else f"{n} bytes"


def _open_regular(path: Path, limits: Limits, missing_ok: bool) -> tuple[int, int] | None:
    """(fd, size) of a regular file within the size limit, or None when missing and ``missing_ok``."""
    try:
        # O_NONBLOCK: opening a FIFO left where a file should be must not wait for a writer
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except (FileNotFoundError, NotADirectoryError):  # ENOTDIR: a parent is a file, so this one does not exist
        if missing_ok:
            return None
        raise BreakfastError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise BreakfastError(f"{path}: is a directory, not a file") from None
    except PermissionError:
        raise BreakfastError(f"{path}: permission denied") from None
    except OSError as exc:
        raise BreakfastError(f"{path}: cannot open ({exc.strerror or exc.__class__.__name__})") from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise BreakfastError(f"{path}: is a directory, not a file")
        if not stat.S_ISREG(info.st_mode):
            raise BreakfastError(f"{path}: not a regular file")
        if info.st_size > limits.max_bytes:
            raise BreakfastError(f"{path}: larger than {_size_text(limits.max_bytes)} ({info.st_size} bytes)")
    except BaseException:
        os.close(fd)
        raise
    return fd, info.st_size


def check_file(path, limits: Limits = DEFAULT_LIMITS) -> None:
    """That ``path`` is a regular file within ``limits`` (for files another library then reads)."""
    fd, _ = _open_regular(Path(path), limits, missing_ok=False)
    os.close(fd)


def read_bytes(path, limits: Limits = DEFAULT_LIMITS, missing_ok: bool = False) -> bytes | None:
    """A regular file's bytes, at most ``limits.max_bytes``; None when missing and ``missing_ok``."""
    path = Path(path)
    opened = _open_regular(path, limits, missing_ok)
    if opened is None:
        return None
    fd, _ = opened
    try:
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            total += len(chunk)
            if total > limits.max_bytes:  # grew while we read it
                raise BreakfastError(f"{path}: larger than {_size_text(limits.max_bytes)}")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise BreakfastError(f"{path}: cannot read ({exc.strerror or exc.__class__.__name__})") from None
    finally:
        os.close(fd)


def read_text(path, limits: Limits = DEFAULT_LIMITS, missing_ok: bool = False) -> str | None:
    """A UTF-8 text file through :func:`read_bytes` (a leading BOM is dropped)."""
    data = read_bytes(path, limits, missing_ok)
    if data is None:
        return None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BreakfastError(f"{path}: not UTF-8 text (bad byte at offset {exc.start})") from None
    if "\x00" in text:
        raise BreakfastError(f"{path}: binary data (a NUL byte), not text")
    return text[1:] if text.startswith("\ufeff") else text


def _check_events(text: str, source: str, limits: Limits) -> None:
    """Depth and expanded size of a YAML document from its event stream (nothing is built).

    ``expanded`` counts the nodes of the document up to the current event as if every
    alias were written out in full; an anchored node's expanded size is known when it ends."""
    starts: list[tuple[int, str | None]] = []  # open collections: (expanded at their start, anchor)
    anchors: dict[str, int] = {}  # finished anchor -> expanded size
    expanded = 0
    for ev in yaml.parse(text, Loader=_Loader):
        if isinstance(ev, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            if len(starts) >= limits.max_depth:
                line = f" at line {ev.start_mark.line + 1}" if ev.start_mark else ""
                raise BreakfastError(f"{source}: nested deeper than {limits.max_depth} levels{line}")
            starts.append((expanded, ev.anchor))
            expanded += 1
        elif isinstance(ev, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            begin, anchor = starts.pop()
            if anchor is not None:
                anchors[anchor] = expanded - begin
        elif isinstance(ev, yaml.ScalarEvent):
            if ev.anchor is not None:
                anchors[ev.anchor] = 1
            expanded += 1
        elif isinstance(ev, yaml.AliasEvent):
            if any(anchor == ev.anchor for _, anchor in starts):
                raise BreakfastError(f"{source}: recursive alias *{ev.anchor} (a node that contains itself)")
            expanded += anchors.get(ev.anchor, 1)  # an undefined alias is the composer's error
        elif isinstance(ev, yaml.DocumentEndEvent):
            anchors.clear()
        if expanded > limits.max_nodes:
            raise BreakfastError(f"{source}: more than {limits.max_nodes} nodes once aliases are expanded")


def parse_yaml(text: str, source: str, limits: Limits = DEFAULT_LIMITS):
    """A YAML document (safe types only) within ``limits``; errors name ``source``."""
    if len(text.encode("utf-8", "surrogatepass")) > limits.max_bytes:
        raise BreakfastError(f"{source}: larger than {_size_text(limits.max_bytes)}")
    try:
        _check_events(text, source, limits)
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise BreakfastError(f"{source}: not valid YAML{where}: {problem}") from None
    except ValueError as exc:  # e.g. an integer over Python's digit limit
        raise BreakfastError(f"{source}: a value cannot be read ({str(exc).split(':')[0]})") from None
    except (RecursionError, MemoryError):
        raise BreakfastError(f"{source}: too large or too deeply nested to read") from None


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number JSON allows")


def _json_depth_ok(doc, max_depth: int) -> bool:
    """Iteratively: no list or object nested deeper than max_depth."""
    todo = [(doc, 1)] if isinstance(doc, (list, dict)) else []
    while todo:
        node, depth = todo.pop()
        if depth > max_depth:
            return False
        todo.extend((child, depth + 1) for child in (node.values() if isinstance(node, dict) else node)
                    if isinstance(child, (list, dict)))  # only containers: a scalar adds no depth
    return True


def parse_json(text: str, source: str, limits: Limits = DEFAULT_LIMITS):
    """A JSON document within ``limits`` (no NaN or Infinity); errors name ``source``."""
    if len(text) > limits.max_bytes:
        raise BreakfastError(f"{source}: larger than {_size_text(limits.max_bytes)}")
    try:
        doc = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise BreakfastError(f"{source}: not valid JSON at line {exc.lineno}: {exc.msg}") from None
    except RecursionError:
        raise BreakfastError(f"{source}: nested deeper than {limits.max_depth} levels") from None
    except ValueError as exc:
        raise BreakfastError(f"{source}: not valid JSON: {str(exc).split(':')[0]}") from None
    if not _json_depth_ok(doc, limits.max_depth):
        raise BreakfastError(f"{source}: nested deeper than {limits.max_depth} levels")
    return doc


def read_yaml(path, limits: Limits = DEFAULT_LIMITS, missing_ok: bool = False):
    text = read_text(path, limits, missing_ok)
    return None if text is None else parse_yaml(text, str(path), limits)


def read_json(path, limits: Limits = DEFAULT_LIMITS, missing_ok: bool = False):
    text = read_text(path, limits, missing_ok)
    return None if text is None else parse_json(text, str(path), limits)


def read_doc(path, limits: Limits = DEFAULT_LIMITS, missing_ok: bool = False):
    """The entry point for any data file: JSON for ``.json``, else YAML (a superset of JSON)."""
    reader = read_json if str(path).lower().endswith(".json") else read_yaml
    return reader(path, limits, missing_ok)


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


def check_keys(doc: dict, source: str, known, what: str = "top-level key") -> dict:
    """No key but ``known`` (in their order) in the mapping ``doc``; otherwise one line that names
    the file, says which keys it may hold and suggests the nearest of ours ("did you mean").
    The unknown key itself is never printed: a file that is not ours (``--catalog /etc/shadow``)
    must not have its contents shown, since the tool may run with more rights than whoever
    chose the path, and a near-copy of one of our keys (``root`` for ``robot``) is contents too."""
    import difflib

    known = list(known)
    unknown = [k for k in doc if k not in known]
    if not unknown:
        return doc
    near = [m for k in unknown for m in difflib.get_close_matches(str(k).lower(), known, n=1, cutoff=0.6)]
    hint = f" (did you mean '{near[0]}'?)" if near else ""
    count = f"{len(unknown)} unknown {what}s" if len(unknown) > 1 else f"an unknown {what}"
    raise BreakfastError(f"{source}: {count}{hint}; it may hold only {', '.join(known)}")
