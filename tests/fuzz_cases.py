"""Hostile inputs for the CLI, shared by tests/test_fuzz.py (small, in `make test`) and
bench/bench_fuzz.py (large): seeded generators of command lines over every command and option
(found by walking the typer app, so a new option is fuzzed without listing it) and of corrupted
files of every kind the tool reads, and one checker that classifies what happened.

A case fails when it gives a traceback, an exit code other than 0 and 2, a signal, runs over
the hang limit, prints more than one line after ``error:``, or is rejected (exit != 0) yet
changed the store.
"""

from __future__ import annotations

import json
import os
import random
import shutil
import signal
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HANG_S = 20.0
MIB = 2**20


# -- the template: a store and one valid file of every kind ------------------------------------

def build_template(root: Path) -> dict[str, Path]:
    """A taught store (paper-7, two days logged) and valid input files, under ``root``."""
    import numpy as np

    from breakfast_cli.cli_support import AppState
    from breakfast_cli.memory import episodic, stm
    from breakfast_cli.resources import preset_path

    root.mkdir(parents=True, exist_ok=True)
    store_dir = root / "store"
    state = AppState(store_dir)
    episodic.teach(state.store, state.catalog, episodic.load_preset(preset_path("paper-7"), state.catalog))
    for name in ("fruit-plate", "honey-milk"):
        b = episodic.find(state.memory(), name)
        stm.log_day(state.store, b.name, b.items, "eaten")
    files = {"store": store_dir}
    files["catalog"] = root / "catalog.yaml"
    shutil.copyfile(ROOT / "data" / "objects.yaml", files["catalog"])
    files["scene"] = root / "scene.yaml"
    shutil.copyfile(ROOT / "sim_scenes" / "household.yaml", files["scene"])
    files["preset"] = root / "preset.yaml"
    shutil.copyfile(ROOT / "data" / "breakfasts" / "paper-7.yaml", files["preset"])
    files["model"] = root / "model"
    shutil.copytree(ROOT / "data" / "perception", files["model"])
    files["camera"] = root / "camera.json"
    files["camera"].write_text(json.dumps({
        "intrinsics": {"width": 64, "height": 48, "fx": 55.4, "fy": 55.4, "cx": 32, "cy": 24},
        "camera_pose": {"R": [[1, 0, 0], [0, -1, 0], [0, 0, -1]], "t": [-1.5, 0.0, 1.6]}}))
    import cv2

    files["rgb"] = root / "rgb.png"
    cv2.imwrite(str(files["rgb"]), np.full((48, 64, 3), 120, np.uint8))
    files["depth"] = root / "depth.npy"
    np.save(files["depth"], np.full((48, 64), 1.2, np.float32))
    files["depth_png"] = root / "depth.png"
    cv2.imwrite(str(files["depth_png"]), np.full((48, 64), 1200, np.uint16))
    files["names"] = root / "obj.names"
    files["names"].write_text("milk\ncup\n")
    files["cfg"] = root / "yolo.cfg"
    files["cfg"].write_text("[net]\nwidth=64\nheight=64\n[convolutional]\nfilters=7\nsize=1\n[region]\nclasses=2\nnum=1\n")
    files["weights"] = root / "yolo.weights"
    files["weights"].write_bytes(bytes(64))
    files["file"] = root / "a-file"
    files["file"].write_text("x")
    files["dir"] = root / "a-dir"
    files["dir"].mkdir()
    files["fifo"] = root / "a-fifo"
    os.mkfifo(files["fifo"])
    return files


def snapshot(home: Path) -> dict[str, object]:
    """Every entry of a store, its subdirectories too (but the lock): a file's bytes (or, past
    16 MiB, its size, inode and mtime: a rewrite is a new inode), a link's target, a mark for others."""
    if not home.is_dir():
        return {}
    out: dict[str, object] = {}
    for p in sorted(home.rglob("*")):
        if p.name == ".lock":
            continue
        key = str(p.relative_to(home))
        st = p.lstat()
        if p.is_symlink():
            out[key] = ("link", os.readlink(p))
        elif p.is_file():
            out[key] = p.read_bytes() if st.st_size <= 16 * MIB else ("big", st.st_size, st.st_ino, st.st_mtime_ns)
        elif not p.is_dir():
            out[key] = ("special", st.st_mode)
    return out


# -- hostile values -----------------------------------------------------------------------------

HOSTILE_INTS = ["-1", "-5", "0", "-0", "2147483648", "4294967296", "99999999999999999999", "9" * 400,
                "nan", "inf", "1e9", "1.5", "", " ", "0x10", "١٢", "--json", "-", "1_000"]
HOSTILE_FLOATS = ["nan", "-nan", "inf", "-inf", "-1", "1e309", "1e9", "", "abc", "0x1p3", "١", "1e-400"]
HOSTILE_STRINGS = ["", " ", "\t", "🍳", "ü" * 90, "a" * 5000, "milk,,cup", ",", "../../x", "../../../../tmp/x",
                   "/dev/null/x", "a/b", "a\\b", "-x", "--help-me", "..", ".", "null", "~", "$HOME", "%s%s%n",
                   "milk,cup," * 50, "\u202e", "CON", "nul", "'; DROP TABLE", "0..", "..5", "5..1", "-1..3",
                   "1,1", "0..99999999999", "0.." + "9" * 50]
# Paths a command may WRITE (outputs, --home).  The fuzz runs as root on a real machine, and root
# writes anywhere: an earlier generator had /etc/passwd and / here, and `graph --out /etc/passwd`,
# rightly accepted, overwrote it.  So only: files and directories inside the sandbox (FILE, DIR, FIFO,
# LOOP, RO_DIR), paths that cannot be created (/proc/..., /dev/null/...), and the harmless devices.
HOSTILE_PATH_NAMES = ["/proc/breakfast-x", "/dev/null/x", "/dev/full", "/dev/null", "", ".", "x" * 300, "é" * 200,
                      "FILE", "DIR", "FIFO", "LOOP", "RO_DIR", "../../fuzz-out", "no/such/dir/x.png"]
# Paths a command only READS (catalog, scene, presets, images): system files are fine here.
HOSTILE_READ_PATHS = HOSTILE_PATH_NAMES + ["/etc/passwd", "/", "/dev/zero", "/proc/self/mem", "/proc/self/status"]
WRITE_OPTIONS = ("--home", "--out", "--captures", "--plot", "--model-dir", "--video")
WRITE_SAFE = {"/proc/breakfast-x", "/dev/null/x", "/dev/full", "/dev/null"}
VALID_STRINGS = ["fruit-plate", "honey-milk", "milk-in-a-cup", "milk,cup", "paper-7", "text", "json", "dot",
                 "kitchen-1", "dining", "0..1", "2", "0,1", "builtin", "all", "large-20"]


def _path_value(rng: random.Random, files: dict, scratch: Path, hostile: bool, read_only: bool = False) -> str:
    if not hostile:
        return str(scratch / rng.choice(["out", "o/x.png", "caps", "g.txt"]))
    v = rng.choice(HOSTILE_READ_PATHS if read_only else HOSTILE_PATH_NAMES)
    return {"FILE": str(scratch / "a-file"), "DIR": str(scratch / "a-dir"), "FIFO": str(scratch / "a-fifo"),
            "LOOP": str(scratch / "loop"), "RO_DIR": str(scratch / "ro-dir" / "x")}.get(v, v)


def assert_sandboxed(args: list[str], work: Path) -> None:
    """A generator bug must never aim a write outside the sandbox: every value of a writing option
    resolves inside ``work`` or is a path that cannot be written to harm."""
    root = os.path.normpath(os.path.abspath(work))
    cwd = os.path.join(root, "scratch", "a", "b")
    for opt, value in zip(args, args[1:]):
        if opt not in WRITE_OPTIONS or value in WRITE_SAFE or not value.strip():
            continue
        where = os.path.normpath(os.path.join(cwd, value))  # lexical: the sandbox's own links stay inside
        if not (where + os.sep).startswith(root + os.sep):
            raise AssertionError(f"fuzz generator aimed {opt} outside the sandbox: {value[:80]}")


def _value(rng, param, files, scratch, hostile: bool) -> str:
    kind = param.type.name
    name = param.name
    if kind == "int":
        return rng.choice(HOSTILE_INTS) if hostile else str(rng.choice([0, 1, 2, 3, 5]))
    if kind == "float":
        return rng.choice(HOSTILE_FLOATS) if hostile else rng.choice(["0", "0.01", "0.1"])
    if kind == "path" or name in ("image", "depth", "camera"):
        if name in ("image", "depth", "camera"):
            if hostile:
                return _path_value(rng, files, scratch, True, read_only=True)
            return str(files[{"image": "rgb", "depth": "depth", "camera": "camera"}[name]])
        return _path_value(rng, files, scratch, hostile)
    if name in ("home", "catalog", "scene"):
        if hostile:
            return _path_value(rng, files, scratch, True, read_only=name != "home")
        # the case's own copy of the store (fresh_home), never the template
        return str({"home": scratch.parent.parent.parent / "home", "catalog": files["catalog"],
                    "scene": files["scene"]}[name])
    if name in ("from_file", "preset") and not hostile:
        return rng.choice(["paper-7", str(files["preset"])])
    if name == "detector" and not hostile:
        return rng.choice(["builtin", f"darknet:{files['cfg']},{files['weights']},{files['names']}", "onnx:a,b"])
    return rng.choice(HOSTILE_STRINGS) if hostile else rng.choice(VALID_STRINGS)


def leaf_commands():
    """(path, click command) for every command of the app."""
    import typer.main

    from breakfast_cli.cli import app

    def walk(cmd, path):
        if hasattr(cmd, "commands"):
            for n, sub in cmd.commands.items():
                yield from walk(sub, path + [n])
        else:
            yield path, cmd

    root = typer.main.get_command(app)
    return root, list(walk(root, []))


# Commands that do minutes of work when every value is valid: fuzzed only with at least one
# hostile value of an option that is checked before any work starts (--ros and ros-driver would
# also talk to whatever ROS master answers: never with valid values)
HEAVY_WORDS = ("--sim", "--sim-place", "--image", "capture", "train", "eval", "table1", "table2", "table3", "all",
               "creativity-sweep", "--ros", "ros-driver")
PRECHECKED = {"seed": "-1", "days": "0", "workers": "0", "images": "0", "views": "0", "count": "0",
              "stm_days": "0", "samples": "0", "loo_samples": "0", "seeds": "-1..2", "captures": "/dev/null/x",
              "out": "/dev/null/x", "model_dir": "/dev/null/x", "plot": "/dev/null/x"}


def cli_case(rng: random.Random, files: dict, scratch: Path) -> list[str]:
    """One command line: maybe hostile global options, a command, some of its options."""
    root, commands = leaf_commands()
    path, cmd = rng.choice(commands)
    args: list[str] = []
    for p in root.params:
        if p.name in ("home", "catalog", "scene") and rng.random() < 0.15:
            args += [p.opts[0], _value(rng, p, files, scratch, hostile=rng.random() < 0.7)]
    args += path
    for p in cmd.params:
        if rng.random() > 0.45:
            continue
        hostile = rng.random() < 0.5
        if getattr(p, "is_flag", False):
            args.append(p.opts[0])
            continue
        value = _value(rng, p, files, scratch, hostile)
        if p.param_type_name == "argument":
            args.append(value)
        else:
            args += [p.opts[0], value]
    # a generated "hostile" value may still be accepted ("١٢" is 12 to Python, "." a writable directory):
    # a heavy command always gets one value that must be refused before any work
    if any(w in args for w in HEAVY_WORDS):
        options = [p for p in cmd.params if p.name in PRECHECKED]
        if options:
            p = rng.choice(options)
            args += [p.opts[0], PRECHECKED[p.name]]
        else:
            args += ["--seeds", "-1..2"]  # a command with nothing checked up front: make it a usage error
    if rng.random() < 0.02:  # argv noise: an unknown option, a stray value
        args.insert(rng.randrange(len(args) + 1), rng.choice(["--nope", "extra", "--json=1", "-h"]))
    assert_sandboxed(args, scratch.parent.parent.parent)
    return args


# -- corrupted files ----------------------------------------------------------------------------

FILE_KINDS = ("memory", "stm", "household", "catalog", "scene", "preset", "camera", "model_meta", "model_forest",
              "yolo_names", "yolo_cfg", "image", "depth_npy", "depth_png")


def _random_tree(rng: random.Random, depth: int = 0):
    r = rng.random()
    if depth > 3 or r < 0.35:
        return rng.choice([None, True, False, 0, -1, 1.5, 1e308, -1e308, 2**70, "", "milk", "🍳", "a" * 300,
                           "x: y", [], {}, "NaN"])
    if r < 0.65:
        return [_random_tree(rng, depth + 1) for _ in range(rng.randrange(5))]
    return {rng.choice(["name", "items", "k", "days", "objects", "tables", "breakfasts", "schema_version", "room",
                        "catalog", "scene", "path", "copy", "size", "slots", 1, "é"]): _random_tree(rng, depth + 1)
            for _ in range(rng.randrange(5))}


def _mutate_leaf(rng: random.Random, doc):
    """A valid document with one value replaced by something of the wrong type or range."""
    holders = []

    def walk(node):
        if isinstance(node, dict):
            for k in list(node):
                holders.append((node, k))
                walk(node[k])
        elif isinstance(node, list):
            for i in range(len(node)):
                holders.append((node, i))
                walk(node[i])

    walk(doc)
    for _ in range(rng.randrange(1, 4)):
        if holders:
            node, k = rng.choice(holders)
            node[k] = _random_tree(rng, 2)
    return doc


def _yaml_text(doc, rng: random.Random) -> str:
    import yaml

    return yaml.safe_dump(doc, allow_unicode=True, default_flow_style=rng.random() < 0.5)


RECIPES = ("truncate", "flip", "binary", "random_tree", "mutate", "deep_yaml", "deep_json", "alias_bomb",
           "recursive_alias", "huge_sparse", "big_real", "symlink_loop", "symlink_dangling", "symlink_dev",
           "directory", "fifo", "empty", "utf16", "nul", "bad_utf8", "numbers", "many")


def write_corrupt(kind: str, recipe: str, rng: random.Random, valid: bytes, target: Path) -> None:
    """Replace ``target`` with a corrupted version of the valid bytes, by ``recipe``."""
    if target.is_dir() and not target.is_symlink():
        shutil.rmtree(target)
    elif os.path.lexists(target):
        target.unlink()
    is_json = kind in ("stm", "household", "camera", "model_meta")
    binary_kind = kind in ("image", "depth_npy", "depth_png", "model_forest")
    data: bytes | None = None
    if recipe == "truncate":
        data = valid[: rng.randrange(max(1, len(valid)))]
    elif recipe == "flip":
        b = bytearray(valid)
        for _ in range(rng.randrange(1, 20)):
            if b:
                b[rng.randrange(len(b))] = rng.randrange(256)
        data = bytes(b)
    elif recipe == "binary":
        data = os.urandom(rng.randrange(1, 4096))
    elif recipe == "random_tree" and not binary_kind:
        tree = _random_tree(rng)
        data = (json.dumps(tree) if is_json else _yaml_text(tree, rng)).encode()
    elif recipe == "mutate" and not binary_kind:
        try:
            import yaml

            doc = json.loads(valid) if is_json else yaml.safe_load(valid.decode())
            doc = _mutate_leaf(rng, doc)
            data = (json.dumps(doc) if is_json else _yaml_text(doc, rng)).encode()
        except Exception:  # noqa: BLE001  (a text kind that is not a document: names, cfg)
            data = valid + b"\n" + str(_random_tree(rng)).encode()
    elif recipe == "deep_yaml":
        d = rng.choice([70, 1000, 50_000])
        data = ("breakfasts: " + "[" * d + "]" * d + "\n").encode() if not is_json else None
    elif recipe == "deep_json" or (recipe == "deep_yaml" and is_json):
        d = rng.choice([70, 1000, 50_000])
        data = ('{"k": 5, "days": ' + "[" * d + "]" * d + "}").encode()
    elif recipe == "alias_bomb":
        text = 'a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
        for i in range(1, 10):
            text += f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]\n"
        data = (text + "breakfasts: [{name: x, items: *a9}]\nobjects: *a9\ntables: *a9\n").encode()
    elif recipe == "recursive_alias":
        data = b"breakfasts: &a [*a]\nobjects: &b {x: *b}\n"
    elif recipe == "huge_sparse":
        with open(target, "wb") as fh:
            fh.truncate(rng.choice([17 * MIB, 65 * MIB, 100 * 2**30]))
        return
    elif recipe == "big_real":
        reps = rng.choice([2, 10, 200])
        data = valid * reps
    elif recipe == "symlink_loop":
        target.symlink_to(target)
        return
    elif recipe == "symlink_dangling":
        target.symlink_to(target.parent / "no-such-file")
        return
    elif recipe == "symlink_dev":
        target.symlink_to(rng.choice(["/dev/zero", "/dev/urandom", "/dev/null", "/proc/self/mem", "/"]))
        return
    elif recipe == "directory":
        target.mkdir()
        return
    elif recipe == "fifo":
        os.mkfifo(target)
        return
    elif recipe == "empty":
        data = b""
    elif recipe == "utf16":
        data = valid.decode("utf-8", "replace").encode("utf-16")
    elif recipe == "nul":
        i = rng.randrange(max(1, len(valid)))
        data = valid[:i] + b"\x00" + valid[i:]
    elif recipe == "bad_utf8":
        i = rng.randrange(max(1, len(valid)))
        data = valid[:i] + b"\xff\xfe\xc3" + valid[i:]
    elif recipe == "numbers":
        text = valid.decode("utf-8", "replace")
        import re

        data = re.sub(r"\d+(\.\d+)?", lambda m: rng.choice(["nan", "1e999", "-1", "0", "1e308", "-.inf", ".nan",
                                                                "99999999999999999999", m.group(0)]), text).encode()
    elif recipe == "many":
        data = valid + (b"\n" if not valid.endswith(b"\n") else b"")
        if kind == "memory":
            data = ("schema_version: 1\nbreakfasts:\n" + "".join(
                f"  - {{name: b{i}, items: [milk, cup]}}\n" for i in range(rng.choice([2, 5000])))).encode()
    if data is None:  # a recipe that does not apply to this kind: plain garbage then
        data = os.urandom(64)
    target.write_bytes(data)


def image_corruption(kind: str, recipe: str, rng: random.Random, valid: bytes) -> bytes | None:
    """Extra corruptions for images and arrays: headers that lie about the size."""
    import struct
    import zlib

    if kind == "image" and recipe in ("numbers", "many"):
        w, h = rng.choice([(50_000, 50_000), (100_000, 1), (1, 1), (0, 0), (65535, 65535)])
        ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
        chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))  # noqa: E731
        return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b"")
    if kind == "depth_npy" and recipe in ("numbers", "many", "mutate", "random_tree"):
        shape = rng.choice(["(100000, 100000)", "(48, 64)", "(-1,)", "()", "(48, 64, 3)"])
        dtype = rng.choice(["<f4", "|O", "<c16", "|b1", "<U5"])
        header = f"{{'descr': '{dtype}', 'fortran_order': False, 'shape': {shape}, }}".encode()
        header += b" " * (63 - len(header) % 64) + b"\n"
        return b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header + os.urandom(rng.randrange(0, 512))
    return None


@dataclass
class FileCase:
    kind: str
    recipe: str
    seed: int
    args: list[str] = field(default_factory=list)


def file_case_target(kind: str, files: dict, home: Path, scratch: Path) -> tuple[Path, list[list[str]]]:
    """Where a corrupted file of this kind goes, and the commands that read it."""
    f = files
    if kind == "memory":
        return home / "memory.yaml", [["memory", "list"], ["serve"], ["teach", "zz", "--items", "juice,glass"],
                                      ["surprise", "--seed", "0"], ["memory", "forget", "fruit-plate"], ["graph"]]
    if kind == "stm":
        return home / "stm.json", [["stm", "show"], ["serve"], ["eat", "fruit-plate"], ["stm", "clear"]]
    if kind == "household":
        return home / "household.json", [["memory", "list"], ["serve", "fruit-plate"], ["household", "show"]]
    if kind == "catalog":
        t = scratch / "catalog.yaml"
        return t, [["--home", str(scratch / "fresh"), "--catalog", str(t), "teach", "x", "--items", "milk"],
                   ["--home", str(scratch / "fresh"), "--catalog", str(t), "memory", "list"]]
    if kind == "scene":
        t = scratch / "scene.yaml"
        return t, [["--scene", str(t), "serve", "fruit-plate"], ["--scene", str(t), "serve"]]
    if kind == "preset":
        t = scratch / "preset.yaml"
        return t, [["teach", "--from-file", str(t)], ["reproduce", "creativity", "--preset", str(t), "--seeds", "0..1",
                                                     "--samples", "20"],
                   # a fresh --home: a preset on the taught home would be refused before it is read
                   ["--home", str(scratch / "fresh"), "simulate-days", "--preset", str(t), "--days", "2"]]
    img = ["teach", "x", "--image"]
    if kind == "camera":
        t = scratch / "camera.json"
        return t, [img + [str(f["rgb"]), "--depth", str(f["depth"]), "--camera", str(t)]]
    if kind in ("model_meta", "model_forest"):
        d = scratch / "model"
        if not d.exists():
            shutil.copytree(f["model"], d)
        t = d / ("model.json" if kind == "model_meta" else "rtrees.yml.gz")
        return t, [["perception", "eval", "--images", "1", "--model-dir", str(d)],
                   ["capture", "--views", "1", "--out", str(scratch / "cap"), "--detector", "builtin", "--seed", "1"]]
    if kind in ("yolo_names", "yolo_cfg"):
        names, cfg = scratch / "obj.names", scratch / "yolo.cfg"
        for src, dst in ((f["names"], names), (f["cfg"], cfg)):
            if not dst.exists():
                shutil.copyfile(src, dst)
        t = names if kind == "yolo_names" else cfg
        return t, [img + [str(f["rgb"]), "--detector", f"darknet:{cfg},{f['weights']},{names}"]]
    if kind == "image":
        t = scratch / "rgb.png"
        return t, [img + [str(t), "--depth", str(f["depth"]), "--camera", str(f["camera"])]]
    if kind == "depth_npy":
        t = scratch / "depth.npy"
        return t, [img + [str(f["rgb"]), "--depth", str(t), "--camera", str(f["camera"])]]
    t = scratch / "depth.png"
    return t, [img + [str(f["rgb"]), "--depth", str(t), "--camera", str(f["camera"])]]


def valid_bytes(kind: str, files: dict) -> bytes:
    src = {"memory": files["store"] / "memory.yaml", "stm": files["store"] / "stm.json",
           "household": files["store"] / "household.json", "catalog": files["catalog"], "scene": files["scene"],
           "preset": files["preset"], "camera": files["camera"], "model_meta": files["model"] / "model.json",
           "model_forest": files["model"] / "rtrees.yml.gz", "yolo_names": files["names"], "yolo_cfg": files["cfg"],
           "image": files["rgb"], "depth_npy": files["depth"], "depth_png": files["depth_png"]}[kind]
    return src.read_bytes()


# -- running and judging ------------------------------------------------------------------------

class Hang(BaseException):
    pass


def _alarm(signum, frame):
    raise Hang()


@dataclass
class Outcome:
    args: list[str]
    exit_code: int | None
    seconds: float
    stderr: str
    failures: list[str]
    cpu: float | None = None  # CPU seconds, where measured (the second campaign's families)


def run_in_process(args: list[str], home: Path, cwd: Path, hang_s: float = HANG_S) -> Outcome:
    """`breakfast ARGS` in this process (BREAKFAST_HOME=home, in cwd), judged."""
    from typer.testing import CliRunner

    from breakfast_cli.cli import app

    before = snapshot(home)
    old_cwd = os.getcwd()
    os.chdir(cwd)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, hang_s)
    t0 = time.perf_counter()
    hung = False
    try:
        result = CliRunner().invoke(app, args, env={"BREAKFAST_HOME": str(home), "COLUMNS": "80"},
                                    prog_name="breakfast")
    except Hang:
        hung, result = True, None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        os.chdir(old_cwd)
    seconds = time.perf_counter() - t0
    if hung or (result is not None and isinstance(result.exception, Hang)):
        return Outcome(args, None, seconds, "", ["hang"])
    stderr = result.stderr if result.stderr_bytes is not None else ""
    return Outcome(args, result.exit_code, seconds, stderr,
                   judge(result.exit_code, result.stdout + stderr, stderr, result.exception, before, snapshot(home)))


def judge(code, output: str, stderr: str, exception, before, after) -> list[str]:
    failures = []
    if exception is not None and not isinstance(exception, SystemExit):
        failures.append(f"traceback:{type(exception).__name__}")
    elif "Traceback (most recent call last)" in output:
        failures.append("traceback")
    if code not in (0, 2) and not failures:
        failures.append(f"exit:{code}")
    lines = [line for line in stderr.splitlines() if line.strip()]
    if code == 2 and lines and lines[0].startswith("error:") and len(lines) != 1:
        failures.append("multi-line error")
    if code != 0 and before != after:
        failures.append("store changed by a rejected command")
    return failures


def run_subprocess(args: list[str], home: Path, cwd: Path, hang_s: float = HANG_S) -> Outcome:
    """`python -m breakfast_cli ARGS` in a fresh process: real exit codes and signals."""
    import subprocess
    import sys

    before = snapshot(home)
    t0 = time.perf_counter()
    try:
        proc = subprocess.run([sys.executable, "-m", "breakfast_cli", *args], cwd=cwd, capture_output=True, text=True,
                              timeout=hang_s, env={**os.environ, "BREAKFAST_HOME": str(home), "COLUMNS": "80"},
                              errors="replace")
    except subprocess.TimeoutExpired:
        return Outcome(args, None, time.perf_counter() - t0, "", ["hang"])
    seconds = time.perf_counter() - t0
    if proc.returncode < 0:
        return Outcome(args, proc.returncode, seconds, proc.stderr, [f"signal:{-proc.returncode}"])
    return Outcome(args, proc.returncode, seconds, proc.stderr,
                   judge(proc.returncode, proc.stdout + proc.stderr, proc.stderr, None, before, snapshot(home)))


def fresh_home(files: dict, work: Path) -> Path:
    home = work / "home"
    if home.exists():
        shutil.rmtree(home)
    shutil.copytree(files["store"], home)
    return home


def fresh_scratch(work: Path) -> Path:
    scratch = work / "scratch" / "a" / "b"
    top = work / "scratch"
    if top.exists():
        for p in top.rglob("*"):  # a fuzzed chmod or read-only entry must not stop the cleanup
            try:
                p.chmod(0o700) if p.is_dir() and not p.is_symlink() else None
            except OSError:
                pass
        shutil.rmtree(top, ignore_errors=True)
    scratch.mkdir(parents=True)
    (scratch / "loop").symlink_to(scratch / "loop")
    (scratch / "a-file").write_text("x")
    (scratch / "a-dir").mkdir()
    os.mkfifo(scratch / "a-fifo")
    (scratch / "ro-dir").mkdir(mode=0o555)  # read-only, except for root
    return scratch


def run_cli_case(rng: random.Random, files: dict, work: Path, subprocess_share: float = 0.0) -> Outcome:
    home, scratch = fresh_home(files, work), fresh_scratch(work)
    args = cli_case(rng, files, scratch)
    runner = run_subprocess if rng.random() < subprocess_share else run_in_process
    return runner(args, home, scratch)


def run_file_case(kind: str, recipe: str, seed: int, files: dict, work: Path, subprocess_share: float = 0.0) -> Outcome:
    rng = random.Random(seed)
    home, scratch = fresh_home(files, work), fresh_scratch(work)
    target, commands = file_case_target(kind, files, home, scratch)
    valid = valid_bytes(kind, files)
    special = image_corruption(kind, recipe, rng, valid)
    if special is not None:
        if os.path.lexists(target):
            target.unlink()
        target.write_bytes(special)
    else:
        write_corrupt(kind, recipe, rng, valid, target)
    if recipe == "mutate" and rng.random() < 0.2 and target.is_file():
        target.chmod(0o000)  # unreadable (root reads it anyway)
    args = rng.choice(commands)
    assert_sandboxed(args, work)
    runner = run_subprocess if rng.random() < subprocess_share else run_in_process
    out = runner(args, home, scratch)
    out.args = [f"<{kind}:{recipe}:{seed}>", *args]
    return out
