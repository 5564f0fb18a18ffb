"""--shard K/N: the K-th of N disjoint parts of a run's tasks, in one JSON file; and merging.

A shard file holds the run's configuration (RunConfig, with software versions and the
household files' digests), which tasks it ran and their results.  Merging checks that
every shard comes from the same configuration and that together they hold each task of
the schedule exactly once, then hands back the results as one run would have them.

Part K of N is every N-th task from the K-th on (tasks[K-1::N]): days of one seed are
spread over the shards, so shards of a long protocol take about the same time.
"""

from __future__ import annotations

import base64
import json
import os
from collections import defaultdict
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

FORMAT = "breakfast-cli shard"
FORMAT_VERSION = 1
# a shard holds its tasks' results and the report's few final-table pictures (base64)
SHARD_LIMITS_BYTES = 256 * 2**20


def parse_shard(text: str) -> tuple[int, int]:
    """'2/4' -> (2, 4); K in 1..N."""
    k_text, sep, n_text = text.partition("/")
    try:
        if not sep:
            raise ValueError
        k, n = int(k_text), int(n_text)
    except ValueError:
        raise BreakfastError(f"--shard must look like K/N, e.g. 1/4 (got '{text}')") from None
    if n < 1:
        raise BreakfastError(f"--shard {text}: N must be at least 1")
    if not 1 <= k <= n:
        raise BreakfastError(f"--shard {text}: K must be between 1 and {n}")
    return k, n


def check_out_file(out: Path | None, what: str = "--shard") -> Path:
    """A shard's --out: a file path (its directory is created when the shard is written)."""
    if out is None:
        raise BreakfastError(f"{what} needs --out FILE: the shard's JSON file")
    from breakfast_cli.base.outputs import check_output_dir, check_output_file, check_path_names

    out = Path(out)
    check_path_names(out, "--out")
    if out.is_dir():
        raise BreakfastError(f"--out {out} is a directory: with --shard, --out is the shard's JSON file")
    if out.absolute().parent.is_dir():
        return check_output_file(out, "--out")  # writable, not a FIFO without a reader
    check_output_dir(out.absolute().parent, "--out")  # its directories are created when the shard is written
    return out


def select(tasks: list, k: int, n: int) -> list:
    return tasks[k - 1::n]


def _encode(task, result: dict) -> dict:
    """JSON for one result; only the report's pictures ("final") travel inside a shard."""
    doc = {k: v for k, v in result.items() if k != "captures"}
    if "captures" in result:
        pics = result["captures"] if task.capture == "final" else {}
        doc["captures"] = {name: base64.b64encode(data).decode("ascii") for name, data in pics.items()}
    return doc


def _decode(doc: dict) -> dict:
    out = dict(doc)
    if "captures" in doc:
        out["captures"] = {name: base64.b64decode(text) for name, text in doc["captures"].items()}
    return out


def write_shard(path: Path, config, k: int, n: int, tasks: list, results: dict) -> None:
    doc = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "shard": f"{k}/{n}",
        "config": config.to_json(),
        "tasks": [t.key for t in tasks],
        "results": {t.key: _encode(t, results[t.key]) for t in tasks},
    }
    from breakfast_cli.base.outputs import os_error, write_file

    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise os_error(path, exc) from None
    # a temporary file beside it, renamed when complete; /dev/null discards; ENOSPC is one line
    write_file(path, json.dumps(doc) + "\n", "--out")


def _shard_limits():
    from breakfast_cli.base.yamlio import Limits

    return Limits(max_bytes=SHARD_LIMITS_BYTES)


def read_shard(path: Path) -> dict:
    from breakfast_cli.base.yamlio import read_json

    path = Path(path)
    if not os.path.lexists(path):
        raise BreakfastError(f"{path}: no such shard file")
    doc = read_json(path, _shard_limits())  # the one limited reader: size, depth, FIFOs
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise BreakfastError(f"{path}: not a breakfast-cli shard file (written by --shard K/N --out FILE)")
    if doc.get("format_version") != FORMAT_VERSION:
        raise BreakfastError(f"{path}: shard format version {doc.get('format_version')}, this breakfast-cli reads {FORMAT_VERSION}")
    for key, kind in (("config", dict), ("tasks", list), ("results", dict), ("shard", str)):
        if not isinstance(doc.get(key), kind):
            raise BreakfastError(f"{path}: shard file lacks '{key}'")
    from breakfast_cli.orchestration.shard_schema import validate_shard

    validate_shard(doc, path)  # shards come from other machines: every field checked (shard_schema.py)
    doc["path"] = str(path)
    return doc


# how a differing configuration key is named to the user
_NAMES = {"stm_every": "--stm-every", "stm_days": "--stm-days (the STM window)", "breakfasts": "taught breakfasts",
          "setup_options": "setup_options (the robot's options)", "command": "command",
          "teach_seeds": "teaching-trial seeds", "surprise_seeds": "surprise seeds", "creativity_seeds": "--creativity-seeds",
          "catalog": "catalog file (sha256)", "scene": "scene file (sha256)",
          "numerics": "numerics (BREAKFAST_NUMERICS)"}


def _short(value) -> str:
    text = json.dumps(value, sort_keys=True)
    return text if len(text) <= 60 else text[:57] + "..."


def config_mismatches(a: dict, b: dict) -> list[str]:
    """What differs between two shards' configurations, named for people."""
    out = []
    for key in sorted(set(a) | set(b)):
        if key == "environment":
            ea, eb = a.get(key) or {}, b.get(key) or {}
            for name in sorted(set(ea) | set(eb)):
                if ea.get(name) != eb.get(name):
                    label = _NAMES.get(name, f"{name} version")
                    out.append(f"{label}: {_short(ea.get(name))} vs {_short(eb.get(name))}")
        elif a.get(key) != b.get(key):
            out.append(f"{_NAMES.get(key, key)}: {_short(a.get(key))} vs {_short(b.get(key))}")
    return out


def check_same_config(shards: list[dict]) -> dict:
    first = shards[0]
    for other in shards[1:]:
        diff = config_mismatches(first["config"], other["config"])
        if diff:
            raise BreakfastError(f"{first['path']} and {other['path']} come from different configurations: {'; '.join(diff)}")
    return first["config"]


def describe_keys(keys) -> str:
    """'setup/1/2', 'setup/1/3', 'teach/0/0' -> 'seed 1 days 2-3; seed 0 teaching trial 1'."""
    words = {"setup": ("day", "days"), "teach": ("teaching trial", "teaching trials"), "surprise": ("surprise", "surprises")}
    groups = defaultdict(list)
    for key in keys:
        kind, seed, index = key.split("/")
        groups[(kind, int(seed))].append(int(index) + (1 if kind == "teach" else 0))
    parts = []
    for (kind, seed), idx in sorted(groups.items(), key=lambda g: (g[0][1], g[0][0])):
        one, many = words.get(kind, (kind, kind))
        parts.append(f"seed {seed} {one if len(idx) == 1 else many} {_ranges(sorted(idx))}")
    return "; ".join(parts)


def _ranges(xs: list[int]) -> str:
    """[1, 2, 3, 5] -> '1-3, 5'."""
    spans = [[xs[0], xs[0]]]
    for x in xs[1:]:
        if x == spans[-1][1] + 1:
            spans[-1][1] = x
        else:
            spans.append([x, x])
    return ", ".join(str(a) if a == b else f"{a}-{b}" for a, b in spans)


def schedule_keys(config: dict) -> list[str]:
    """The task keys a configuration's schedule has, in plan order (build_plan's), without planning it."""
    keys = [f"setup/{s}/{d}" for s in config["seeds"] for d in range(1, config["days"] + 1)]
    keys += [f"teach/{s}/{i}" for s in config["teach_seeds"] for i in range(len(config["breakfasts"]))]
    keys += [f"surprise/{s}/{i}" for s in config["surprise_seeds"] for i in range(1, config["surprise_count"] + 1)]
    return keys


def merged_results(shards: list[dict], wanted: list[str]) -> dict:
    """Every task's result from the shards: each task exactly once, or an error naming the gaps.
    ``wanted``: the schedule's task keys (schedule_keys: known before the schedule is planned)."""
    owner: dict[str, list[str]] = defaultdict(list)
    for shard in shards:
        for key in shard["tasks"]:
            owner[key].append(shard["path"])
    unknown = sorted(set(owner) - set(wanted))
    if unknown:
        raise BreakfastError(f"shards hold tasks this configuration does not have: {describe_keys(unknown)}")
    twice = [k for k in wanted if len(owner.get(k, ())) > 1]  # (a dict lookup per key: linear)
    if twice:
        where = sorted({p for k in twice for p in owner[k]})
        raise BreakfastError(f"duplicated shard: {describe_keys(twice)} are in more than one of {', '.join(where)}")
    missing = [k for k in wanted if k not in owner]
    if missing:
        raise BreakfastError(f"missing shard: no shard holds {describe_keys(missing)} "
                             f"({len(missing)} of {len(wanted)} tasks)")
    by_path = {s["path"]: s for s in shards}
    return {k: _decode(by_path[owner[k][0]]["results"][k]) for k in wanted}
