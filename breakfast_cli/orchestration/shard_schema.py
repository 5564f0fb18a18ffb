"""What a shard file may hold: a schema, checked before `reproduce merge` plans or writes anything.

Shards come from other machines (CI artifacts), so a merge treats them as untrusted input:
every value is checked for its type and range, the run's configuration against the same caps
the commands apply (base/limits.py), task keys against the configuration, results against what
``run_task`` returns, and picture names against plain file names.  A fault is one line naming
the shard and the field: ``SHARD: results["setup/0/1"].outcome.sim_seconds: must be a number ...``.

    validate_shard(doc, path)    # raises BreakfastError; the checked document is used as is

Unknown keys are refused in the configuration (it is re-planned from) and in a task's result
kind; an outcome's, an object's and the robot's extra keys are kept (a newer robot may report
more), but only as small plain data (finite numbers, short text, at most 3 levels).  Every key
a setup writes today has its range (views, grasp, mistaken_for, timing, contacts, ...); the
ideal robot's robot_seed is null.
"""

from __future__ import annotations

import base64
import binascii
import math
import re

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_COUNT, MAX_DAYS, MAX_SEED, MAX_SEEDS, MAX_SIM_SEEDS, NAME_MAX

COMMANDS = ("simulate-days", "table1", "table2", "table3", "all")
MAX_BREAKFASTS = 10_000  # a preset or memory of this many breakfasts still plans in seconds
MAX_ITEMS = 256  # items in one breakfast or one outcome (a catalog rarely has 30 objects)
MAX_TEXT = 4096  # characters in a note, a name, a path
MAX_PICTURE_BYTES = 16 * 2**20  # one final-table PNG is ~100 kB
MAX_PICTURES = 16  # pictures in one task's result (the report keeps one per task)
MAX_SECONDS = 1e7  # a setup's simulated or wall seconds: months
MAX_METRES = 1e3
# a plain file name: no separator, not hidden (so not '.' or '..'), no control character, a .png
PICTURE_NAME = re.compile(r"[^./\\\x00-\x1f\x7f][^/\\\x00-\x1f\x7f]*\.png")
PATH_LIKE = re.compile(r"[\ud800-\udfff]|\.\.")  # undecodable bytes (surrogates) or '..' anywhere
KEY = re.compile(r"(setup|teach|surprise)/(0|[1-9][0-9]{0,9})/(0|[1-9][0-9]{0,9})")
OBJECT_NAME = re.compile(r"[a-z][a-z0-9_]{0,199}")  # a catalog object's name (house/catalog.py), nothing path-like
WORD = re.compile(r"[a-z][a-z0-9_-]{0,39}")  # a grasp's axis or approach: a word the planner chose
MAX_VIEWS = 10_000  # looks at one object in one setup (a setup makes a few; a retry a few more)
MAX_CONTACTS = 10**6  # objects touched, knocked over or moved in one setup


class Fault(Exception):
    """A schema fault: where (a dotted path) and what."""

    def __init__(self, where: str, what: str):
        super().__init__(f"{where}: {what}")


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _bool(v, where):
    if not isinstance(v, bool):
        raise Fault(where, f"must be true or false (got {_show(v)})")
    return v


def _int(v, where, lo, hi):
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise Fault(where, f"must be a whole number from {lo} to {hi} (got {_show(v)})")
    return v


def _num(v, where, lo=0.0, hi=MAX_SECONDS, null=False):
    if v is None and null:
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
        raise Fault(where, f"must be a number from {lo:g} to {hi:g}{' or null' if null else ''} (got {_show(v)})")
    return v


def _str(v, where, max_len=MAX_TEXT, null=False):
    if v is None and null:
        return v
    if not isinstance(v, str) or len(v) > max_len:
        raise Fault(where, f"must be text of at most {max_len} characters (got {_show(v)})")
    return v


def _list(v, where, max_len):
    if not isinstance(v, list):
        raise Fault(where, f"must be a list (got {_show(v)})")
    if len(v) > max_len:
        raise Fault(where, f"holds {len(v)} entries; at most {max_len}")
    return v


def _dict(v, where, required=(), optional=(), extra=False):
    if not isinstance(v, dict):
        raise Fault(where, f"must be a mapping (got {_show(v)})")
    missing = [k for k in required if k not in v]
    if missing:
        raise Fault(where, f"lacks '{missing[0]}'")
    if not extra:
        unknown = sorted(str(k) for k in v if k not in required and k not in optional)
        if unknown:
            raise Fault(where, f"has an unknown key '{unknown[0][:40]}'")
    return v


def _plain(v, where, depth=0) -> None:
    """JSON plain data, small: finite numbers, short text, lists and mappings at most 3 deep."""
    if v is None or isinstance(v, (bool, int)):
        return
    if isinstance(v, float):
        if not math.isfinite(v):
            raise Fault(where, "must be a finite number")
        return
    if isinstance(v, str):
        if len(v) > MAX_TEXT:
            raise Fault(where, f"is longer than {MAX_TEXT} characters")
        return
    if depth >= 3 or not isinstance(v, (list, dict)) or len(v) > 1000:
        raise Fault(where, f"must be a small plain value (got {_show(v)})")
    for k, x in (v.items() if isinstance(v, dict) else enumerate(v)):
        _plain(x, f"{where}.{str(k)[:40]}", depth + 1)


def _scalar_extras(d: dict, known, where) -> None:
    """Keys a newer robot may report beside the known ones: kept, but only as small plain data."""
    for k, v in d.items():
        if k not in known:
            _plain(v, f"{where}.{str(k)[:40]}")


def _seeds(v, where, cap):
    _list(v, where, cap)
    seen = set()
    for i, s in enumerate(v):
        _int(s, f"{where}[{i}]", 0, MAX_SEED)
        if s in seen:
            raise Fault(where, f"seed {s} is listed twice")
        seen.add(s)
    return v


# -- the configuration --------------------------------------------------------------------------

CONFIG_KEYS = ("command", "seeds", "days", "stm_every", "stm_days", "preset", "breakfasts", "teach_seeds",
               "surprise_seeds", "surprise_count", "creativity_seeds", "setup_options", "report_pictures",
               "environment")


def check_config(c, where="config") -> None:
    _dict(c, where, required=CONFIG_KEYS)
    if c["command"] not in COMMANDS:
        raise Fault(f"{where}.command", f"must be one of {', '.join(COMMANDS)} (got {_show(c['command'])})")
    _seeds(c["seeds"], f"{where}.seeds", MAX_SIM_SEEDS)
    _int(c["days"], f"{where}.days", 1, MAX_DAYS)
    _int(c["stm_every"], f"{where}.stm_every", 1, MAX_DAYS)
    _int(c["stm_days"], f"{where}.stm_days", 1, MAX_DAYS)
    _str(c["preset"], f"{where}.preset", null=True)
    _list(c["breakfasts"], f"{where}.breakfasts", MAX_BREAKFASTS)
    if not c["breakfasts"]:
        raise Fault(f"{where}.breakfasts", "is empty: a run teaches at least one breakfast")
    names = set()
    for i, b in enumerate(c["breakfasts"]):
        at = f"{where}.breakfasts[{i}]"
        _dict(b, at, required=("name", "items"))
        _str(b["name"], f"{at}.name", 200)
        for j, item in enumerate(_list(b["items"], f"{at}.items", MAX_ITEMS)):
            _str(item, f"{at}.items[{j}]", 200)
        if b["name"] in names:
            raise Fault(f"{at}.name", f"'{b['name'][:40]}' appears twice")
        names.add(b["name"])
    _seeds(c["teach_seeds"], f"{where}.teach_seeds", MAX_SIM_SEEDS)
    _seeds(c["surprise_seeds"], f"{where}.surprise_seeds", MAX_SIM_SEEDS)
    _int(c["surprise_count"], f"{where}.surprise_count", 1, MAX_COUNT)
    _seeds(c["creativity_seeds"], f"{where}.creativity_seeds", MAX_SEEDS)
    opts = _dict(c["setup_options"], f"{where}.setup_options", optional=("robot", "recovery", "robot_seed",
                                                                         "camera_correction"))
    if "robot" in opts and opts["robot"] not in ("realistic", "ideal"):
        raise Fault(f"{where}.setup_options.robot", f"must be realistic or ideal (got {_show(opts['robot'])})")
    if "recovery" in opts:
        _bool(opts["recovery"], f"{where}.setup_options.recovery")
    if "robot_seed" in opts:
        _int(opts["robot_seed"], f"{where}.setup_options.robot_seed", 0, MAX_SEED)
    if opts.get("camera_correction") is not None:
        corr = _dict(opts["camera_correction"], f"{where}.setup_options.camera_correction",
                     required=("translation_m", "rotation_xyzw"))
        for key, n in (("translation_m", 3), ("rotation_xyzw", 4)):
            vs = _list(corr[key], f"{where}.setup_options.camera_correction.{key}", n)
            if len(vs) != n:
                raise Fault(f"{where}.setup_options.camera_correction.{key}", f"must hold {n} numbers")
            for j, x in enumerate(vs):
                _num(x, f"{where}.setup_options.camera_correction.{key}[{j}]", -10.0, 10.0)
    _bool(c["report_pictures"], f"{where}.report_pictures")
    env = _dict(c["environment"], f"{where}.environment", extra=True)
    for k, v in env.items():
        _str(v, f"{where}.environment.{str(k)[:40]}", 200, null=True)


# -- tasks and results --------------------------------------------------------------------------

OBJECT_KEYS = {"item": None, "delivered": None, "pe": None, "me": None, "ge": None, "user_fetch": None,
               "pose_error_m": None, "attempts": None, "perceived_error_m": None, "recoveries": None, "note": None,
               "views": None, "mistaken_for": None, "grasp": None}


def _word(v, where, pattern, null=True):
    if v is None and null:
        return v
    if not isinstance(v, str) or not pattern.fullmatch(v):
        raise Fault(where, f"must be {'null or ' if null else ''}a plain name (got {_show(v)})")
    return v


def _object(o, where) -> None:
    _dict(o, where, required=("item", "delivered", "pe", "me", "ge", "user_fetch"), extra=True)
    _word(o["item"], f"{where}.item", OBJECT_NAME, null=False)
    for flag in ("delivered", "pe", "me", "ge", "user_fetch"):
        _bool(o[flag], f"{where}.{flag}")
    for key in ("pose_error_m", "perceived_error_m"):
        if key in o:
            _num(o[key], f"{where}.{key}", 0.0, MAX_METRES, null=True)
    if "attempts" in o:
        _int(o["attempts"], f"{where}.attempts", 0, 10_000)
    if "recoveries" in o:
        for j, r in enumerate(_list(o["recoveries"], f"{where}.recoveries", 1000)):
            _str(r, f"{where}.recoveries[{j}]", 200)
    if "note" in o:
        _str(o["note"], f"{where}.note")
    if "views" in o:
        _int(o["views"], f"{where}.views", 0, MAX_VIEWS)
    if "mistaken_for" in o:
        _word(o["mistaken_for"], f"{where}.mistaken_for", OBJECT_NAME)
    if o.get("grasp") is not None:
        g = _dict(o["grasp"], f"{where}.grasp", extra=True)
        for k in ("axis", "approach"):
            if k in g:
                _word(g[k], f"{where}.grasp.{k}", WORD, null=False)  # a grasp has both (world/scoring.py)
        _scalar_extras(g, {"axis", "approach"}, f"{where}.grasp")
    _scalar_extras(o, OBJECT_KEYS, where)


ROBOT_NUMBERS = ("camera_error_m", "camera_mount_error_m")
CONTACT_KEYS = ("distractors", "other_objects", "knocked_over", "moved", "obstacles_touched")  # world/contacts.py


def _robot(r, where) -> None:
    _dict(r, where, extra=True)
    if "kind" in r and r["kind"] not in ("realistic", "ideal"):
        raise Fault(f"{where}.kind", f"must be realistic or ideal (got {_show(r['kind'])})")
    if "household" in r:
        _str(r["household"], f"{where}.household", 200)
    if r.get("robot_seed") is not None or r.get("kind") != "ideal":  # the ideal robot has no seed: null
        if "robot_seed" in r:
            _int(r["robot_seed"], f"{where}.robot_seed", 0, MAX_SEED)
    for flag in ("recovery", "calibrated"):
        if flag in r:
            _bool(r[flag], f"{where}.{flag}")
    if "localisation_error_m" in r:
        loc = _dict(r["localisation_error_m"], f"{where}.localisation_error_m", required=("mean", "max"))
        for k in ("mean", "max"):
            _num(loc[k], f"{where}.localisation_error_m.{k}", 0.0, MAX_METRES)
    for k in ROBOT_NUMBERS:
        if k in r:
            _num(r[k], f"{where}.{k}", 0.0, MAX_METRES)
    _scalar_extras(r, {"kind", "household", "robot_seed", "recovery", "calibrated", "localisation_error_m",
                       *ROBOT_NUMBERS}, where)


def _outcome(o, where) -> None:
    _dict(o, where, required=("correct", "objects", "sim_seconds", "wall_seconds"), extra=True)
    _bool(o["correct"], f"{where}.correct")
    for j, obj in enumerate(_list(o["objects"], f"{where}.objects", MAX_ITEMS)):
        _object(obj, f"{where}.objects[{j}]")
    _num(o["sim_seconds"], f"{where}.sim_seconds")
    _num(o["wall_seconds"], f"{where}.wall_seconds")
    if "robot" in o:
        _robot(o["robot"], f"{where}.robot")
    if o.get("video") is not None:
        v = _dict(o["video"], f"{where}.video", required=("path", "format", "frames", "bytes"))
        _str(v["path"], f"{where}.video.path")
        _str(v["format"], f"{where}.video.format", 8)
        _int(v["frames"], f"{where}.video.frames", 0, 10**7)
        _int(v["bytes"], f"{where}.video.bytes", 0, 2**40)
    if "timing" in o:
        t = _dict(o["timing"], f"{where}.timing", extra=True)
        for k in ("wall_seconds", "cpu_seconds"):
            if k in t:
                _num(t[k], f"{where}.timing.{k}")
        _scalar_extras(t, {"wall_seconds", "cpu_seconds"}, f"{where}.timing")
    if "contacts" in o:
        c = _dict(o["contacts"], f"{where}.contacts", extra=True)
        for k in CONTACT_KEYS:
            if k in c:
                _int(c[k], f"{where}.contacts.{k}", 0, MAX_CONTACTS)
        _scalar_extras(c, CONTACT_KEYS, f"{where}.contacts")
    if o.get("record") is not None:
        rec = _dict(o["record"], f"{where}.record", extra=True)
        for k in ("bytes", "messages", "topics"):
            if k in rec:
                _int(rec[k], f"{where}.record.{k}", 0, 2**40)
        for k in ("path", "format"):
            if k in rec:
                _str(rec[k], f"{where}.record.{k}")
        _scalar_extras(rec, {"path", "format", "bytes", "messages", "topics"}, f"{where}.record")
    _scalar_extras(o, {"correct", "objects", "sim_seconds", "wall_seconds", "robot", "video", "timing", "contacts",
                       "record"}, where)


def check_picture_name(name, where) -> str:
    """A plain file name: no separator, no '..', not absolute, not hidden, a .png (what a setup writes)."""
    if not isinstance(name, str) or len(name.encode("utf-8", "surrogatepass")) > NAME_MAX \
            or not PICTURE_NAME.fullmatch(name) or PATH_LIKE.search(name):
        raise Fault(where, f"picture name {_show(name)} is not a plain file name like dining-final.png")
    return name


def _captures(c, where) -> None:
    caps = _dict(c, where, extra=True)
    if len(caps) > MAX_PICTURES:
        raise Fault(where, f"holds {len(caps)} pictures; at most {MAX_PICTURES}")
    for name, text in caps.items():
        check_picture_name(name, f"{where} name")
        at = f"{where}[{name!r}]"
        if not isinstance(text, str) or len(text) > MAX_PICTURE_BYTES * 4 // 3 + 4:
            raise Fault(at, "must be base64 text of a picture of at most 16 MiB")
        try:
            data = base64.b64decode(text, validate=True)
        except (binascii.Error, ValueError):
            raise Fault(at, "is not valid base64") from None
        if not data.startswith(b"\x89PNG\r\n\x1a\n"):
            raise Fault(at, "is not a PNG picture")


def check_result(key: str, r, where) -> None:
    kind = key.split("/", 1)[0]
    if kind == "teach":
        _dict(r, where, required=("learning_error", "seen"))
        _bool(r["learning_error"], f"{where}.learning_error")
        for j, s in enumerate(_list(r["seen"], f"{where}.seen", MAX_ITEMS)):
            _str(s, f"{where}.seen[{j}]", 200)
        return
    _dict(r, where, required=("outcome",), optional=("captures",))
    _outcome(r["outcome"], f"{where}.outcome")
    if "captures" in r:
        _captures(r["captures"], f"{where}.captures")


def check_task_key(key, config: dict, where) -> None:
    """kind/seed/index, its seed among the configuration's and its index within its range."""
    m = KEY.fullmatch(key) if isinstance(key, str) else None
    if m is None:
        raise Fault(where, f"{_show(key)} is not a task key like setup/0/1")
    kind, seed, index = m.group(1), int(m.group(2)), int(m.group(3))
    seeds, lo, hi = {"setup": (config["seeds"], 1, config["days"]),
                     "teach": (config["teach_seeds"], 0, len(config["breakfasts"]) - 1),
                     "surprise": (config["surprise_seeds"], 1, config["surprise_count"])}[kind]
    if seed not in seeds:
        raise Fault(where, f"task {key}: seed {seed} is not among the configuration's {kind} seeds")
    if not lo <= index <= hi:
        raise Fault(where, f"task {key}: index {index} is outside {lo}..{hi}")


def expected_tasks(config: dict) -> int:
    """How many tasks the configuration's schedule has (before it is planned)."""
    return (len(config["seeds"]) * config["days"] + len(config["teach_seeds"]) * len(config["breakfasts"])
            + len(config["surprise_seeds"]) * config["surprise_count"])


def validate_shard(doc: dict, path) -> None:
    """Every field of a shard (already known to be a mapping of this format); one line on a fault."""
    try:
        _str(doc.get("shard"), "shard", 40)
        m = re.fullmatch(r"([1-9][0-9]{0,6})/([1-9][0-9]{0,6})", doc["shard"])
        if m is None or int(m.group(1)) > int(m.group(2)):
            raise Fault("shard", f"must look like K/N with 1 <= K <= N (got {_show(doc['shard'])})")
        check_config(doc.get("config"))
        config = doc["config"]
        tasks = _list(doc.get("tasks"), "tasks", expected_tasks(config))
        results = _dict(doc.get("results"), "results", extra=True)
        seen = set()
        for i, key in enumerate(tasks):
            check_task_key(key, config, f"tasks[{i}]")
            if key in seen:
                raise Fault(f"tasks[{i}]", f"task {key} is listed twice")
            seen.add(key)
        if set(results) != seen:
            odd = sorted(set(results) ^ seen)[0]
            raise Fault("results", f"task {str(odd)[:40]} is in {'results' if odd in results else 'tasks'} only")
        for key in tasks:
            check_result(key, results[key], f"results[{key!r}]")
    except Fault as exc:
        raise BreakfastError(f"{path}: {exc}") from None
