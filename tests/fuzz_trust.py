"""The third fuzz campaign's families (issue 35), registered in tests/fuzz_hardening.py beside the
second's, so bench/bench_fuzz.py runs them at scale and tests/test_fuzz_hardening.py a few:

* gui http: raw requests to a real `breakfast gui` on 127.0.0.1 (one server per worker process,
  with a token or without): hostile Host headers, cookies another app set, deep or broken JSON,
  bodies cut short.  Never a 500, a foreign Host always a 421 that tells nothing, the server
  still answers after, and no traceback in its log.
* recording paths: `record layout --out`, a GIF video and a recording's publication aimed at
  links, device nodes of the case's own, FIFOs, directories, dangling links: a special file is
  never replaced, a link stays a link, a new file gets the umask's mode, no partial file left.
* shard values: a real shard of either robot with one known value set in or out of its range:
  in range it merges, out of range it is one line naming the key and nothing is written.
* store keys: every store file with a misspelt or foreign top-level key (carrying a marker):
  one line naming the file, never the marker, the store unchanged.
* argument files: every command that reads a file given on its command line, given a corrupted
  one (or ''): one line, exit 2, ros-driver never reaching for its ROS master first.
"""

from __future__ import annotations

import atexit
import copy
import json
import os
import random
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import fuzz_cases as fc

FAMILIES = ("gui http", "recording paths", "shard values", "store keys", "argument files")
MARKER = "zq-secret-7f3a"


# -- gui http -------------------------------------------------------------------------------------

_SERVERS: dict[bool, dict] = {}
TOKEN = "fuzz-token-0123456789abcdef"


def _server(files: dict, work: Path, with_token: bool) -> dict:
    """A `breakfast gui` of this worker process on 127.0.0.1 (started once, stopped by pid at exit)."""
    got = _SERVERS.get(with_token)
    if got is not None and got["proc"].poll() is None:
        return got
    home = Path(tempfile.mkdtemp(prefix="gui-home-", dir=work))
    import shutil

    shutil.rmtree(home)
    shutil.copytree(files["store"], home)
    cmd = [sys.executable, "-m", "breakfast_cli", "--home", str(home), "gui", "--port", "0", "--json"]
    cmd += ["--token", TOKEN] if with_token else []
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    try:
        doc = json.loads(line)
    except ValueError:
        proc.kill()
        proc.wait()
        raise RuntimeError(f"breakfast gui did not start: {line[:200]!r} {proc.stderr.read()[-300:]!r}") from None
    err: list[str] = []
    threading.Thread(target=lambda: err.extend(proc.stderr), daemon=True).start()
    got = {"proc": proc, "port": doc["port"], "err": err, "home": home}
    _SERVERS[with_token] = got

    def stop(p=proc):
        if p.poll() is None:
            os.kill(p.pid, signal.SIGTERM)
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                os.kill(p.pid, signal.SIGKILL)
    atexit.register(stop)
    return got


def _exchange(port: int, data: bytes, read: bool = True) -> bytes:
    with socket.create_connection(("127.0.0.1", port), timeout=30) as s:
        s.sendall(data)
        if not read:
            return b""
        out = b""
        while True:
            try:
                chunk = s.recv(65536)
            except (ConnectionResetError, socket.timeout):
                return out
            if not chunk:
                return out
            out += chunk


ODD_COOKIES = ["a/b=1", "x,y=2", "(c)=3", "<d>=4", "@e=5", "f?=6", "g h=7", '"q"=8', "=9", ";;", "é=1", "a=\x7f"]
PATHS = ["/api/memory", "/api/status", "/api/stm", "/api/teach", "/api/bring", "/api/forget", "/api/surprise",
         "/api/surprise/reject", "/", "/api/catalog"]


def run_gui_case(rng: random.Random, files: dict, work: Path) -> fc.Outcome:
    with_token = rng.random() < 0.5
    try:
        srv = _server(files, work, with_token)
    except RuntimeError as exc:
        return fc.Outcome(["<gui start>"], None, 0.0, str(exc), ["server did not start"])
    port = srv["port"]
    own = f"127.0.0.1:{port}"
    host = rng.choice([own, own, f"localhost:{port}", f"evil.example:{port}", "evil.example", f"127.0.0.2:{port}",
                       f"127.0.0.1:{port + 1}", "", "a" * 300, f"[::1]:{port}", f"LOCALHOST:{port}"])
    foreign = host.lower() not in (own, f"localhost:{port}", f"[::1]:{port}")
    method = rng.choice(["GET", "POST", "POST"])
    path = rng.choice(PATHS)
    headers = [f"Host: {host}"] if host or rng.random() < 0.5 else []
    cookies = rng.sample(ODD_COOKIES, rng.randrange(0, 3))
    if with_token and rng.random() < 0.6:
        cookies.append(f"breakfast_token={TOKEN}")
    if cookies:
        headers.append("Cookie: " + "; ".join(cookies))
    body = b""
    cut = False
    if method == "POST":
        headers += [f"Origin: http://{host}", "Content-Type: application/json"]
        if with_token:
            headers.append(f"X-Breakfast-Token: {TOKEN}")
        depth = rng.choice([0, 20, 500, 5000])
        body = rng.choice([b'{"name": "zz", "items": ["juice", "glass"]}', b"[" * depth + b"]" * depth,
                           b'{"name": ' + b"[" * depth + b"]" * depth + b"}", b"NaN", b"\xff\xfe", b'{"name": "x"',
                           b'{"name": "fruit-plate", "confirm": false}', b""])
        cut = rng.random() < 0.2
        length = len(body) + (rng.randrange(10, 5000) if cut else 0)
        headers.append(f"Content-Length: {length}")
    request = f"{method} {path} HTTP/1.1\r\n" + "".join(h + "\r\n" for h in headers) + "Connection: close\r\n\r\n"
    t0 = time.perf_counter()
    failures = []
    try:
        answer = _exchange(port, request.encode("latin-1") + body, read=not cut)
    except OSError as exc:
        answer, failures = b"", [f"connection:{exc}"]
    status = answer.split(b" ", 2)[1].decode() if answer.startswith(b"HTTP/1.1 ") else None
    if status == "500":
        failures.append("500")
    if foreign and not cut and status is not None and status not in ("421", "400"):
        failures.append(f"foreign host served:{status}")
    if foreign and b"fruit-plate" in answer:
        failures.append("foreign host read the memory")
    time.sleep(0.05)
    alive = _exchange(port, f"GET /api/status HTTP/1.1\r\nHost: {own}\r\nConnection: close\r\n".encode()
                      + (f"X-Breakfast-Token: {TOKEN}\r\n".encode() if with_token else b"") + b"\r\n")
    if not alive.startswith(b"HTTP/1.1 200"):
        failures.append("server stopped answering")
    if any("Traceback" in line for line in srv["err"]):
        failures.append("traceback in the server log")
        srv["err"].clear()
    args = [f"<{method} {path} host={host[:30]!r} token={with_token} body={len(body)}{' cut' if cut else ''}>"]
    return fc.Outcome(args, 0 if not failures else 1, time.perf_counter() - t0, (answer[:200]).decode("latin-1"),
                      failures)


# -- recording paths ------------------------------------------------------------------------------

def _node(d: Path, name: str) -> Path:
    try:
        os.mknod(d / name, stat.S_IFCHR | 0o666, os.stat(f"/dev/{name}").st_rdev)
        return d / name
    except OSError:
        return Path(f"/dev/{name}")


def _record_targets(scratch: Path, suffix: str) -> dict[str, Path]:
    d = scratch / "rec"
    d.mkdir()
    null, zero, full = _node(d, "null"), _node(d, "zero"), _node(d, "full")
    (d / f"real{suffix}").write_bytes(b"old")
    os.chmod(d / f"real{suffix}", 0o640)
    (d / f"link{suffix}").symlink_to(d / f"real{suffix}")
    os.mkfifo(d / f"fifo{suffix}")
    (d / f"to-null{suffix}").symlink_to(null)
    (d / f"to-zero{suffix}").symlink_to(zero)
    (d / f"nowhere{suffix}").symlink_to(d / "missing")
    (d / f"dir{suffix}").mkdir()
    return {"null": null, "zero": zero, "full": full, "regular": d / f"real{suffix}", "link": d / f"link{suffix}",
            "fifo": d / f"fifo{suffix}", "link to null": d / f"to-null{suffix}", "link to zero": d / f"to-zero{suffix}",
            "dangling": d / f"nowhere{suffix}", "directory": d / f"dir{suffix}", "new": d / f"new{suffix}",
            "new in a missing dir": d / "no" / f"x{suffix}"}


def _marks(targets):
    return {k: (os.lstat(p).st_mode, os.lstat(p).st_ino, os.lstat(p).st_rdev) for k, p in targets.items()
            if os.path.lexists(p)}


def run_recording_case(rng: random.Random, files: dict, work: Path) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    how = rng.choice(["layout", "layout", "gif", "mcap"])
    suffix = {"layout": ".json", "gif": ".gif", "mcap": ".mcap"}[how]
    targets = _record_targets(scratch, suffix)
    label = rng.choice(sorted(targets))
    target = targets[label]
    marks = _marks(targets)
    tmpdir = Path(tempfile.gettempdir())
    partial = f".*partial-{os.getpid()}-*"
    before_tmp = set(tmpdir.glob(partial))
    umask = rng.choice([0o022, 0o077, 0o002])
    old = os.umask(umask)
    t0 = time.perf_counter()
    try:
        if how == "layout":
            o = fc.run_in_process(["record", "layout", "--out", str(target)], home, scratch)
        else:
            o = _publish_case(how, target)
            o.seconds = time.perf_counter() - t0
    finally:
        os.umask(old)
    changed = [k for k, m in marks.items() if k not in ("regular",) and (not os.path.lexists(targets[k])
               or (k != "link" and _marks({k: targets[k]})[k] != m) or (k == "link" and not targets[k].is_symlink()))]
    if changed:
        o.failures.append(f"replaced:{','.join(changed)}")
    if o.exit_code == 0:
        if label in ("fifo", "dangling", "directory", "full", "new in a missing dir"):
            o.failures.append(f"accepted:{label}")
        if label == "new" and stat.S_IMODE(os.stat(target).st_mode) != 0o666 & ~umask:
            o.failures.append(f"mode:{oct(stat.S_IMODE(os.stat(target).st_mode))} under umask {oct(umask)}")
        if label in ("regular", "link") and stat.S_IMODE(os.stat(target).st_mode) != 0o640:
            o.failures.append("a replaced file lost its mode")
    left = [p.name for p in (scratch / "rec").rglob("*partial*")] + [p.name for p in set(tmpdir.glob(partial))
                                                                       - before_tmp]
    if left:
        o.failures.append(f"partial left:{left[:2]}")
    o.args = [f"<{how} to {label}>", *o.args[:4]]
    return o


def _publish_case(how: str, target: Path) -> fc.Outcome:
    """A GIF video or a recording's publication, through the library (no simulation needed)."""
    import numpy as np

    from breakfast_cli.base.errors import BreakfastError

    failures = []
    code = 0
    err = ""
    try:
        if how == "gif":
            from breakfast_cli.recording.video import check_video_file, open_video

            check_video_file(target)
            sink = open_video(target)
            sink.add(np.zeros((8, 8, 3), np.uint8))
            sink.close()
        else:
            from breakfast_cli.recording.files import partial_path, publish_file
            from breakfast_cli.base.outputs import check_output_file

            check_output_file(target, "--record")
            tmp = partial_path(target)
            tmp.write_bytes(b"\x89MCAP0\r\n" + bytes(64))
            publish_file(tmp, target)
    except BreakfastError as exc:
        code, err = 2, str(exc)
        if "\n" in err:
            failures.append("multi-line error")
    except Exception as exc:  # noqa: BLE001 - what the family is looking for
        code, err = 1, repr(exc)
        failures.append(f"traceback:{type(exc).__name__}")
    return fc.Outcome([how, str(target)], code, 0.0, err, failures)


# -- shard values ---------------------------------------------------------------------------------

GOOD = {"views": [0, 3, 10_000], "mistaken_for": [None, "milk", "orange_juice"], "axis": ["forward", "side", "top"],
        "approach": ["top", "side"], "moved": [0, 4], "knocked_over": [0, 1], "cpu_seconds": [0.0, 12.5],
        "wall_seconds_t": [0, 30.0]}
BAD = {"views": [-3, 99_999_999, 1.5, "3", None, True], "mistaken_for": ["../../etc/passwd", "Milk", 5, "a/b", ""],
       "axis": ["../x", 7, "", "A"], "approach": ["/tmp/y", None, "x" * 50], "moved": [-5, 10**12, None, "1"],
       "knocked_over": [-1, 2.5], "cpu_seconds": [-1, 1e300, "fast", None], "wall_seconds_t": [-0.5, float("inf")]}


def run_shard_value_case(rng: random.Random, files: dict, work: Path) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    robot = rng.choice(["realistic", "ideal"])
    doc = json.loads(files[f"value_shard_{robot}"].read_text())
    key = rng.choice(sorted(GOOD))
    good = rng.random() < 0.35
    value = rng.choice(GOOD[key] if good else BAD[key])
    outcome = next(r["outcome"] for k, r in sorted(doc["results"].items()) if k.startswith("setup/"))
    obj = next(o for o in outcome["objects"] if o.get("grasp"))
    node = {"views": obj, "mistaken_for": obj, "axis": obj["grasp"], "approach": obj["grasp"],
            "moved": outcome["contacts"], "knocked_over": outcome["contacts"], "cpu_seconds": outcome["timing"],
            "wall_seconds_t": outcome["timing"]}[key]
    name = "wall_seconds" if key == "wall_seconds_t" else key
    node[name] = value
    if rng.random() < 0.3:  # a key a newer robot adds: kept
        obj["believed_delivered"] = rng.choice([True, False])
    shard = scratch / "shard.json"
    shard.write_text(json.dumps(doc))
    out = scratch / "report"
    o = fc.run_in_process(["reproduce", "merge", str(shard), "--out", str(out)], home, scratch)
    if good and o.exit_code != 0:
        o.failures.append(f"refused a value a setup produces:{name}={value!r}")
    if not good and o.exit_code == 0:
        o.failures.append(f"accepted:{name}={value!r}")
    if not good and o.exit_code == 2 and name not in o.stderr and "not valid JSON" not in o.stderr:
        o.failures.append("the error does not name the key")
    if o.exit_code == 2 and out.exists():
        o.failures.append("a refused merge wrote --out")
    o.args = [f"<{robot} {name}={str(value)[:30]!r}>"]
    return o


# -- store keys -----------------------------------------------------------------------------------

STORE_FILES = {
    "memory.yaml": ("yaml", ["schema_version", "breakfasts"], [["memory", "list"], ["teach", "zz", "--items",
                                                                                   "juice,glass"], ["serve"]]),
    "stm.json": ("json", ["schema_version", "k", "days"], [["stm", "show"], ["eat", "fruit-plate"]]),
    "surprises.json": ("json", ["schema_version", "pending", "rejected", "last"], [["surprise", "reject"],
                                                                                   ["memory", "rejected"]]),
    "household.json": ("json", ["schema_version", "catalog", "scene"], [["memory", "list"], ["household", "show"]]),
    "calibration.yaml": ("yaml", ["schema_version", "robot_seed", "calibrated_at", "camera_correction", "procedure",
                                  "residuals"], [["serve", "fruit-plate", "--sim", "--robot-seed", "0"]]),
}


def _misspell(rng: random.Random, key: str) -> str:
    k = list(key)
    r = rng.randrange(5)
    if r == 0 and len(k) > 2:
        del k[rng.randrange(len(k))]
    elif r == 1:
        k.insert(rng.randrange(len(k) + 1), rng.choice("sx_"))
    elif r == 2:
        return key.capitalize() if key != key.capitalize() else key.upper()
    elif r == 3:
        return key.rstrip("s") if key.endswith("s") else key + "s"
    else:
        k[rng.randrange(len(k))] = rng.choice("aeiou")
    out = "".join(k)
    return out if out != key else key + "_"


def run_store_key_case(rng: random.Random, files: dict, work: Path) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    name = rng.choice(sorted(STORE_FILES))
    fmt, known, commands = STORE_FILES[name]
    path = home / name
    doc = {"schema_version": 1}
    if path.exists():
        import yaml

        doc = (json.loads if fmt == "json" else yaml.safe_load)(path.read_text()) or doc
    foreign = rng.random() < 0.4
    if foreign:
        bad = rng.choice([f"root:{MARKER}", f"{MARKER}", f"_apt:*:{MARKER}:0:99999", f"x {MARKER} y"])
        doc[bad] = rng.choice([MARKER, 1, None])
    else:
        victim = rng.choice([k for k in known if k in doc] or ["schema_version"])
        doc[_misspell(rng, victim)] = doc.pop(victim, 1)
        bad = None
    if name == "calibration.yaml" and not foreign:
        doc.setdefault("robot_seed", 0)
    path.write_text(json.dumps(doc) if fmt == "json" else json.dumps(doc))  # JSON is YAML too
    args = rng.choice(commands)
    o = fc.run_in_process(args, home, scratch)
    if o.exit_code != 2:
        o.failures.append(f"unknown key not refused:{o.exit_code}")
    if MARKER in o.stderr:
        o.failures.append("printed a foreign key")
    if o.exit_code == 2 and name not in o.stderr:
        o.failures.append("the error does not name the file")
    o.args = [f"<{name} {'foreign' if foreign else 'misspelt'}>", *args]
    return o


# -- argument files -------------------------------------------------------------------------------

def _argument_commands(t: str, scratch: Path) -> list[tuple[str, list[str]]]:
    return [("scene", ["ros-driver", "--scene", t]), ("scene", ["--scene", t, "household", "update"]),
            ("catalog", ["--home", str(scratch / "fresh"), "--catalog", t, "memory", "list"]),
            ("preset", ["teach", "--from-file", t]), ("preset", ["--home", str(scratch / "fresh"), "simulate-days",
                                                                  "--preset", t, "--days", "1"]),
            ("shard", ["reproduce", "merge", t, "--out", str(scratch / "report")]),
            ("mcap", ["record", "info", t])]


def run_argument_file_case(rng: random.Random, files: dict, work: Path) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    t = scratch / "arg-file"
    kind, args = rng.choice(_argument_commands(str(t), scratch))
    valid = {"scene": files["scene"], "catalog": files["catalog"], "preset": files["preset"],
             "shard": files["shard"], "mcap": files["preset"]}[kind].read_bytes()
    r = rng.random()
    if r < 0.1:
        args = [a if a != str(t) else "" for a in args]
    elif r < 0.15:
        t.mkdir()
    elif r < 0.2:
        os.mkfifo(t)
    elif r > 0.97:
        pass  # missing
    else:
        fc.write_corrupt(kind if kind in fc.FILE_KINDS else "preset", rng.choice(fc.RECIPES), rng, valid, t)
    old = os.environ.get("ROS_MASTER_URI")
    os.environ["ROS_MASTER_URI"] = "http://127.0.0.1:1"  # nothing listens there
    try:
        o = fc.run_in_process(args, home, scratch)
    finally:
        if old is None:
            os.environ.pop("ROS_MASTER_URI", None)
        else:
            os.environ["ROS_MASTER_URI"] = old
    if args[0] == "ros-driver" and "master" in o.stderr.lower():
        o.failures.append("ros-driver reached for the master before checking its scene")
    if args[0] == "ros-driver" and o.exit_code == 0:
        o.failures.append("ros-driver ran")
    o.args = [f"<{kind}>", *args]
    return o


RUNNERS = {"gui http": run_gui_case, "recording paths": run_recording_case, "shard values": run_shard_value_case,
           "store keys": run_store_key_case, "argument files": run_argument_file_case}


def build_extras(root: Path, files: dict) -> dict:
    """A one-setup shard of each robot in which the robot picked an apple (views and a grasp)."""
    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    preset = root / "apple.yaml"
    preset.write_text("schema_version: 1\nbreakfasts:\n  - {name: fruit, items: [apple, banana]}\n")
    for robot in ("realistic", "ideal"):
        out = root / f"value-shard-{robot}.json"
        res = CliRunner().invoke(app, ["simulate-days", "--sim", "--robot", robot, "--days", "1", "--seeds", "0",
                                       "--preset", str(preset), "--shard", "1/1", "--out", str(out)],
                                 env={"BREAKFAST_HOME": str(root / f"value-home-{robot}")})
        assert res.exit_code == 0, res.stderr
        files[f"value_shard_{robot}"] = out
    return files
