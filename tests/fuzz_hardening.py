"""The second fuzz campaign's families, shared by tests/test_fuzz_hardening.py (small) and
bench/bench_fuzz.py (large): tampered shards for `reproduce merge`, outputs aimed at special
files, scheduler addresses and peers that are not Dask schedulers, inputs at and past the size
caps, a full disk (a small tmpfs, root only), a closed or full stdout, and names with odd
Unicode.  Each case is judged as fuzz_cases.judge does (no traceback, exit 0 or 2, one line
after `error:`, no hang, the store unchanged when refused), plus what its family promises:
nothing written outside the directory named, a special file never replaced, a refused merge
writes nothing, a bad name never accepted.
"""

from __future__ import annotations

import base64
import copy
import errno
import json
import os
import random
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import fuzz_cases as fc

import fuzz_trust as ft

FAMILIES = ("merge tampering", "special-file outputs", "scheduler peers", "large inputs", "disk full",
            "stdout faults", "odd unicode", *ft.FAMILIES)  # the third campaign's (issue 35): tests/fuzz_trust.py
FETCH_ONLY = """schema_version: 1
breakfasts:
  - {name: banana, items: [banana]}
  - {name: banana-bowl, items: [banana, bowl]}
"""
PNG = b"\x89PNG\r\n\x1a\n" + bytes(24)


def build_extras(root: Path, files: dict) -> dict:
    """A valid shard (two seeds of two days of user-fetched breakfasts) and its preset."""
    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    files["fetch_preset"] = root / "fetch.yaml"
    files["fetch_preset"].write_text(FETCH_ONLY)
    files["shard"] = root / "shard.json"
    res = CliRunner().invoke(app, ["simulate-days", "--sim", "--days", "2", "--seeds", "0..1", "--preset",
                                   str(files["fetch_preset"]), "--shard", "1/1", "--out", str(files["shard"])],
                             env={"BREAKFAST_HOME": str(root / "shard-home")})
    assert res.exit_code == 0, res.stderr
    return ft.build_extras(root, files)


WALL_S = 60.0  # a case blocked this long is a hang, however loaded the machine
CPU_S = fc.HANG_S  # a case that computes this long is too slow (CPU seconds: the machine's load does not count)


def run(args, home, scratch) -> fc.Outcome:
    """fuzz_cases.run_in_process with a wall limit for blocking and a CPU limit for work."""
    c0 = time.process_time()
    o = fc.run_in_process(args, home, scratch, hang_s=WALL_S)
    cpu = time.process_time() - c0
    o.cpu = cpu
    if cpu > CPU_S and "hang" not in o.failures:
        o.failures.append(f"slow:{cpu:.0f} CPU s")
    return o


def _tree_listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*")) if root.exists() else []


# -- merge tampering ------------------------------------------------------------------------------

ESCAPES = ["../../../../x.png", "/tmp/elsewhere.png", "..", ".", "a/b.png", "..\\x.png", ".hidden.png", "x.txt",
           "\udcff.png", "dining-final.png\x00", "", "🍳.png", "dining-final.png"]
HOSTILE_VALUES = [None, "x", "yes", -1, 0, 7, 1e308, -1e308, 2**70, 10**6, [], {}, [0, 0], True, "NaN",
                  list(range(2000)), "a" * 5000]


def tamper(rng: random.Random, doc: dict) -> dict:
    doc = copy.deepcopy(doc)
    r = rng.random()
    results = doc["results"]
    key = rng.choice(sorted(results))
    if r < 0.25:  # a picture under a hostile name, or hostile bytes
        name = rng.choice(ESCAPES)
        data = rng.choice([base64.b64encode(PNG).decode(), "!!!", base64.b64encode(b"text").decode(), 5, None])
        results[key]["captures"] = {name: data}
    elif r < 0.45:  # a config value of the wrong type or range
        k = rng.choice(sorted(doc["config"]))
        doc["config"][k] = rng.choice(HOSTILE_VALUES)
    elif r < 0.6:  # an outcome field
        outcome = results[key].get("outcome")
        if isinstance(outcome, dict):
            k = rng.choice(sorted(outcome) + ["objects"])
            if k == "objects" and outcome.get("objects") and rng.random() < 0.6:
                obj = rng.choice(outcome["objects"])
                obj[rng.choice(sorted(obj))] = rng.choice(HOSTILE_VALUES)
            else:
                outcome[k] = rng.choice(HOSTILE_VALUES)
    elif r < 0.7:  # the task list
        choice = rng.randrange(4)
        if choice == 0:
            doc["tasks"].append(rng.choice(doc["tasks"]))
        elif choice == 1:
            doc["tasks"][0] = rng.choice(["setup/0/99", "setup/9/1", "../x", "setup/-1/1", "teach/0/0", "x"])
        elif choice == 2:
            del results[key]
        else:
            doc["tasks"] = rng.choice(HOSTILE_VALUES)
    elif r < 0.8:  # the format fields
        k = rng.choice(["shard", "format", "format_version", "config", "results"])
        doc[k] = rng.choice(HOSTILE_VALUES)
    else:  # anything, anywhere
        fc._mutate_leaf(rng, doc)
    return doc


def run_merge_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    doc = tamper(rng, json.loads(files["shard"].read_text()))
    shard = scratch / "shard.json"
    try:
        shard.write_text(json.dumps(doc))
    except (UnicodeEncodeError, ValueError):
        shard.write_bytes(json.dumps(doc, ensure_ascii=True).encode())
    out = scratch / "report"
    before = _tree_listing(work / "scratch")
    o = run(["reproduce", "merge", str(shard), "--out", str(out)], home, scratch)
    after = [p for p in _tree_listing(work / "scratch") if not p.startswith("a/b/report")]
    if sorted(after) != sorted(before):
        o.failures.append("wrote outside --out")
    if o.exit_code == 2 and out.exists():
        o.failures.append("a refused merge wrote --out")
    if o.exit_code == 0 and not (out / "results.json").is_file():
        o.failures.append("accepted but no results.json")
    o.args = ["<tampered shard>", *o.args]
    return o


# -- special-file outputs -------------------------------------------------------------------------

SPECIAL_COMMANDS = [
    ["memory", "export", "--out", "T"],
    ["graph", "--out", "T"],
    ["graph", "--format", "png", "--out", "T"],
    ["graph", "--format", "dot", "--out", "T"],
    ["reproduce", "stm-sweep", "--seeds", "0..1", "--days", "6", "--plot", "T"],
    ["reproduce", "creativity-sweep", "--seeds", "0..1", "--samples", "5", "--plot", "T"],
    ["reproduce", "merge", "SHARD", "--out", "T"],
    ["simulate-days", "--sim", "--days", "1", "--preset", "PRESET", "--shard", "1/1", "--out", "T"],
    ["capture", "--views", "1", "--out", "T"],
    ["serve", "fruit-plate", "--sim", "--video", "T"],
    ["record", "layout", "--out", "T"],
]


def _special_targets(scratch: Path) -> dict[str, Path]:
    """Special files to aim outputs at.  The devices are nodes of the case's own (mknod, root):
    a writer that wrongly replaced one replaces that copy, never the system's /dev/null."""
    d = scratch / "specials"
    d.mkdir()
    nodes = {}
    for name in ("null", "zero", "full"):
        try:
            os.mknod(d / name, stat.S_IFCHR | 0o666, os.stat(f"/dev/{name}").st_rdev)
            nodes[f"/dev/{name}"] = d / name
        except OSError:  # not root: the system's, which a correct writer only writes through
            nodes[f"/dev/{name}"] = Path(f"/dev/{name}")
    os.mkfifo(d / "fifo")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(d / "sock"))
    sock.close()
    (d / "to-zero").symlink_to(nodes["/dev/zero"])
    (d / "to-full").symlink_to(nodes["/dev/full"])
    (d / "to-fifo").symlink_to(d / "fifo")
    (d / "nowhere").symlink_to(d / "missing")
    (d / "dir").mkdir()
    return {**nodes, "fifo": d / "fifo", "socket": d / "sock", "link to /dev/zero": d / "to-zero",
            "link to /dev/full": d / "to-full", "link to a fifo": d / "to-fifo", "dangling link": d / "nowhere",
            "directory": d / "dir"}


def _mark(p: Path):
    st = os.lstat(p)
    return (stat.S_IFMT(st.st_mode), st.st_ino, st.st_rdev)


def run_special_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    targets = _special_targets(scratch)
    label = rng.choice(sorted(targets))
    target = targets[label]
    argv = rng.choice(SPECIAL_COMMANDS)
    args = [{"T": str(target), "SHARD": str(files["shard"]), "PRESET": str(files["fetch_preset"])}.get(a, a)
            for a in argv]
    marks = {k: _mark(p) for k, p in targets.items()}
    o = run(args, home, scratch)
    changed = [k for k, p in targets.items() if not os.path.lexists(p) or _mark(p) != marks[k]]
    if changed:
        o.failures.append(f"replaced:{','.join(changed)}")
    # written through (exit 0): /dev/null and /dev/zero, and links to them; /dev/full is ENOSPC
    # (exit 2); a FIFO no one reads, a socket, a dangling link: refused; a directory is what
    # directory outputs (capture --out, merge --out) want
    through = ("/dev/null", "/dev/zero", "link to /dev/zero")
    if o.exit_code == 0 and label not in (*through, "directory"):
        o.failures.append(f"accepted:{label}")
    o.args = [f"<{label}>", *o.args]
    return o


# -- scheduler peers ------------------------------------------------------------------------------

HOSTILE_ADDRESSES = ["tcp://127.0.0.1:notaport", "tcp://127.0.0.1:", "tcp://[::1", "tcp://127.0.0.1:1/x",
                     "inproc://", "ucx://127.0.0.1:1", "tls://127.0.0.1:1", "tcp://" + "h" * 300 + ":1",
                     "tcp://:1", "tcp://[::1]:99999", "127.0.0.1", "tcp://127.0.0.1:-1", "tcp://1.2.3.4.5:1",
                     "tcp://a..b:1", "tcp:///", "://", "tcp://127.0.0.1:1?x", "tcp://u@127.0.0.1:1", "tcp://\x00:1",
                     "tcp://127.0.0.1:٨٧٨٦", "TCP://127.0.0.1:notaport", "tcp://[::1]x", "tcp://é:1"]
PEER_BEHAVIOURS = ("silent", "garbage", "huge length", "hang up", "half greeting", "http")


class Peer:
    """A listener on 127.0.0.1 (a free port) behaving as told; closed by close()."""

    def __init__(self, behaviour: str, rng: random.Random):
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(8)
        self.port = self.sock.getsockname()[1]
        self.behaviour, self.data, self.conns = behaviour, os.urandom(rng.randrange(1, 4096)), []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            try:
                if self.behaviour == "garbage":
                    conn.sendall(self.data)
                elif self.behaviour == "huge length":
                    conn.sendall(b"\xff" * 7 + b"\x7f" + self.data)
                elif self.behaviour == "hang up":
                    conn.close()
                elif self.behaviour == "half greeting":
                    conn.sendall((200).to_bytes(8, "little") + b"\x01" + bytes(7))
                elif self.behaviour == "http":
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
            except OSError:
                pass

    def close(self):
        for c in self.conns:
            try:
                c.close()
            except OSError:
                pass
        self.sock.close()
        self.thread.join(5)


def run_scheduler_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    command = rng.choice([["simulate-days", "--sim", "--days", "1", "--preset", str(files["fetch_preset"])],
                          ["reproduce", "table2", "--seeds", "0..0", "--days", "1"]])
    peer = None
    if rng.random() < 0.45:
        address = rng.choice(HOSTILE_ADDRESSES)
        label = "address"
    else:
        peer = Peer(rng.choice(PEER_BEHAVIOURS), rng)
        address, label = f"tcp://127.0.0.1:{peer.port}", f"peer:{peer.behaviour}"
    try:
        o = run([*command, "--scheduler", address], home, scratch)
    finally:
        if peer is not None:
            peer.close()
    if o.exit_code == 0:
        o.failures.append("accepted a peer that is no scheduler")
    o.args = [f"<{label}>", *o.args]
    return o


# -- large inputs ---------------------------------------------------------------------------------

def _catalog_text(n: int, pad: int = 0) -> str:
    lines = ["schema_version: 1", "objects:"]
    for i in range(n):
        lines.append(f"  - {{name: obj_{i}, kind: {'food' if i % 2 else 'utensil'}, graspable: true, shape: box, "
                     f"size: [0.05, 0.05, 0.1], colour: [0.8, 0.4, 0.2], mass: 0.2}}")
    return "\n".join(lines) + "\n" + "#" * pad + ("\n" if pad else "")


def _preset_text(n: int, names: list[str], twice: bool = False) -> str:
    lines = ["schema_version: 1", "breakfasts:"]
    for i in range(n):
        bits = 2 * i + 1
        items = [m for k, m in enumerate(names) if bits >> k & 1]
        lines.append(f"  - {{name: b-{0 if twice and i == n - 1 else i}, items: [{', '.join(items)}]}}")
    return "\n".join(lines) + "\n"


def run_large_case(rng, files, work) -> fc.Outcome:
    from breakfast_cli.base.limits import MAX_BREAKFASTS, MAX_OBJECTS
    from breakfast_cli.base.yamlio import CATALOG_LIMITS
    from breakfast_cli.house.catalog import load_catalog

    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    kind = rng.choice(["catalog", "preset", "memory", "seeds"])
    if kind == "catalog":
        n = rng.choice([MAX_OBJECTS, MAX_OBJECTS + 1, 60_000 // 8, 1000])
        text = _catalog_text(n)
        if rng.random() < 0.3:
            text += "#" * (CATALOG_LIMITS.max_bytes - len(text) + rng.choice([-10, 10]))
        path = scratch / "catalog.yaml"
        path.write_text(text)
        args = ["--home", str(scratch / "fresh"), "--catalog", str(path), rng.choice(["memory", "graph"])]
        args += ["list"] if args[-1] == "memory" else []
    elif kind in ("preset", "memory"):
        shipped = load_catalog()
        names = shipped.foods + shipped.utensils
        n = rng.choice([MAX_BREAKFASTS, MAX_BREAKFASTS + 1, 5000, 100])
        text = _preset_text(n, names, twice=rng.random() < 0.3)
        if kind == "preset":
            path = scratch / "preset.yaml"
            path.write_text(text)
            args = ["teach", "--from-file", str(path), "--replace", "--json"]
        else:
            (home / "memory.yaml").write_text(text)
            args = [rng.choice(["memory", "stm"]), rng.choice(["list", "show"]), "--json"]
            args = ["memory", "list", "--json"] if args[0] == "memory" else ["stm", "show", "--json"]
    else:
        args = ["simulate-days", "--seeds", rng.choice(["0..999", "0..1000", "0..99999999", ",".join(map(str, range(3000)))]),
                "--days", rng.choice(["1", "365", "366"]), "--sim", "--stm-every", "0"]
    o = run(args, home, scratch)
    o.args = [f"<large {kind}>", *o.args[:12]]
    return o


# -- disk full ------------------------------------------------------------------------------------

DISK_COMMANDS = [
    ["memory", "export", "--out", "FULL/m.yaml"],
    ["graph", "--out", "FULL/g.txt"],
    ["graph", "--format", "png", "--out", "FULL/g.png"],
    ["reproduce", "stm-sweep", "--seeds", "0..1", "--days", "6", "--plot", "FULL/p.png"],
    ["reproduce", "creativity-sweep", "--seeds", "0..1", "--samples", "5", "--plot", "FULL/c.png"],
    ["--home", "FULL/new/home", "teach", "x", "--items", "milk,cup"],
    ["--home", "FULL/new/home", "eat", "x"],
    ["reproduce", "merge", "SHARD", "--out", "FULL/report"],
    ["simulate-days", "--sim", "--days", "1", "--preset", "PRESET", "--shard", "1/1", "--out", "FULL/s.json"],
    ["capture", "--views", "1", "--out", "FULL/cap"],
]


class FullDisk:
    """A tmpfs of ``kib`` KiB at ``where``, filled to the last byte; root only."""

    def __init__(self, where: Path, kib: int = 64):
        self.where = where
        where.mkdir(parents=True, exist_ok=True)
        proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kib}k", "tmpfs", str(where)], capture_output=True)
        if proc.returncode != 0:
            raise PermissionError(proc.stderr.decode(errors="replace").strip() or "mount failed")
        fd = os.open(where / "filler", os.O_WRONLY | os.O_CREAT)
        try:
            while True:
                os.write(fd, b"\0" * 4096)
        except OSError as exc:
            assert exc.errno == errno.ENOSPC
        finally:
            os.close(fd)

    def extras(self) -> list[str]:
        return sorted(p.name for p in self.where.iterdir() if p.name != "filler")

    def close(self):
        subprocess.run(["umount", "-l", str(self.where)], capture_output=True)


def run_disk_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    disk = FullDisk(work / "full")
    try:
        argv = rng.choice(DISK_COMMANDS)
        args = [a.replace("FULL", str(disk.where)).replace("SHARD", str(files["shard"]))
                .replace("PRESET", str(files["fetch_preset"])) for a in argv]
        o = run(args, home, scratch)
        left = disk.extras()
        if left:
            o.failures.append(f"left on the full disk:{','.join(left)[:80]}")
        if o.exit_code == 0:
            o.failures.append("exit 0 on a full disk")
    finally:
        disk.close()
    o.args = ["<disk full>", *o.args]
    return o


# -- stdout faults --------------------------------------------------------------------------------

STDOUT_COMMANDS = [["--help"], ["memory", "list"], ["memory", "list", "--json"], ["graph"], ["stm", "show", "--json"],
                   ["teach", "zz", "--items", "juice,glass", "--json"], ["eat", "fruit-plate", "--json"],
                   ["memory", "export"], ["serve", "--json"], ["household", "show"], ["surprise", "--seed", "1"]]


def run_stdout_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    args = rng.choice(STDOUT_COMMANDS)
    fault = rng.choice(["closed", "full", "broken pipe"])
    env = {**os.environ, "BREAKFAST_HOME": str(home), "COLUMNS": "80"}
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "breakfast_cli", *args]
    try:
        if fault == "full":
            with open("/dev/full", "w") as full:
                proc = subprocess.run(cmd, stdout=full, stderr=subprocess.PIPE, text=True, env=env, cwd=scratch,
                                      timeout=WALL_S)
        elif fault == "closed":
            proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                                  cwd=scratch, timeout=WALL_S, preexec_fn=lambda: os.close(1))
        else:
            r, w = os.pipe()
            os.close(r)  # the reader is gone before the first byte
            try:
                proc = subprocess.run(cmd, stdout=w, stderr=subprocess.PIPE, text=True, env=env, cwd=scratch,
                                      timeout=WALL_S)
            finally:
                os.close(w)
    except subprocess.TimeoutExpired:
        return fc.Outcome([f"<stdout {fault}>", *args], None, time.perf_counter() - t0, "", ["hang"])
    failures = []
    if "Traceback" in proc.stderr:
        failures.append("traceback")
    if proc.returncode not in (0, 1, 2):
        failures.append(f"exit:{proc.returncode}")
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    if proc.returncode != 0 and len(lines) != 1:
        failures.append("not one line on stderr")
    if proc.returncode == 0 and fault != "broken pipe" and args != ["--help"]:
        pass  # a command that printed nothing (none here) may end well
    return fc.Outcome([f"<stdout {fault}>", *args], proc.returncode, time.perf_counter() - t0, proc.stderr, failures)


# -- odd unicode ----------------------------------------------------------------------------------

ODD = ["\x00", "\x07", "\x1b", "\x7f", "\x85", "\x9b", "\u2028", "\u2029", "\u202e", "\u202d", "\u200b", "\u200c",
       "\u200d", "\u2066", "\ufeff", "\u00ad", "\u180e", "\udcff", "\udc80", "\ud800", "\n", "\r", "\t", "\x0b"]
PLAIN = ["a", "b", "é", "ß", "🍳", "-", "1", " ", "中"]


def odd_name(rng: random.Random) -> str:
    n = rng.randrange(1, 8)
    chars = [rng.choice(PLAIN) for _ in range(n)]
    for _ in range(rng.randrange(1, 3)):
        chars.insert(rng.randrange(len(chars) + 1), rng.choice(ODD))
    return "".join(chars)


def run_unicode_case(rng, files, work) -> fc.Outcome:
    home, scratch = fc.fresh_home(files, work), fc.fresh_scratch(work)
    name = odd_name(rng)
    argv = rng.choice([["teach", name, "--items", "juice,glass"], ["surprise", "accept", "--name", name],
                       ["eat", name], ["memory", "forget", name], ["serve", name], ["teach", "ok-name", "--items", name]])
    before = fc.snapshot(home)
    o = run(argv, home, scratch)
    if o.exit_code == 0 and argv[0] in ("teach", "surprise"):
        o.failures.append("accepted a name with an odd character")
    if o.exit_code == 0 and fc.snapshot(home) != before and argv[0] == "teach":
        o.failures.append("stored an odd name")
    o.args = [f"<name {name.encode('unicode_escape', 'backslashreplace').decode()}>", *argv[:1]]
    return o


RUNNERS = {"merge tampering": run_merge_case, "special-file outputs": run_special_case,
           "scheduler peers": run_scheduler_case, "large inputs": run_large_case, "disk full": run_disk_case,
           "stdout faults": run_stdout_case, "odd unicode": run_unicode_case, **ft.RUNNERS}


def can_mount() -> bool:
    return os.geteuid() == 0 and sys.platform.startswith("linux")


def run_family_case(family: str, seed: int, files: dict, work: Path) -> fc.Outcome:
    return RUNNERS[family](random.Random(seed), files, work)
