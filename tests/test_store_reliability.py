"""Concurrent writers lose nothing; a writer killed mid-write leaves the old file intact."""

import os
import signal
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import pytest
import yaml

from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.memory import episodic
from breakfast_cli.memory.store import Store, temp_prefix
from conftest import cli_subprocess

# 200 distinct item sets: a food, with at most one utensil and one more food, enumerated deterministically
CAT = load_catalog()


def distinct_sets(n):
    foods, utensils = CAT.foods, CAT.utensils
    out = []
    for f in foods:
        for u in [None, *utensils]:
            for g in [None, *foods]:
                items = {f, *(x for x in (u, g) if x)}
                key = tuple(sorted(items))
                if key not in {tuple(sorted(o)) for o in out}:
                    out.append(items)
                if len(out) == n:
                    return out
    raise AssertionError("not enough sets")


@pytest.mark.slow
def test_eight_concurrent_teachers_lose_nothing(tmp_path):
    home = tmp_path / "shared"
    sets = distinct_sets(200)
    workers = []
    for w in range(8):
        cmds = [
            f"{sys.executable} -m breakfast_cli --home {home} teach w{w}-{i} --items {','.join(sorted(sets[w * 25 + i]))}"
            for i in range(25)
        ]
        workers.append(" && ".join(cmds))
    # 8 shell workers at once, each running 25 `breakfast teach` processes one after another
    procs = [subprocess.Popen(["bash", "-c", worker]) for worker in workers]
    assert [p.wait(timeout=600) for p in procs] == [0] * 8
    doc = yaml.safe_load((home / "memory.yaml").read_text())
    names = {b["name"] for b in doc["breakfasts"]}
    assert names == {f"w{w}-{i}" for w in range(8) for i in range(25)}
    assert len(episodic.load(Store(home), CAT)) == 200
    assert not [p for p in home.iterdir() if p.suffix == ".tmp"]


@pytest.mark.slow
def test_concurrent_serves_take_distinct_days(tmp_path):
    home = tmp_path / "h"
    cli_subprocess("--home", home, "teach", "--from-file", "paper-7")
    with ThreadPoolExecutor(6) as pool:
        list(pool.map(lambda _: cli_subprocess("--home", home, "serve", "--seed", "1"), range(12)))
    days = [d["day"] for d in __import__("json").loads((home / "stm.json").read_text())["days"]]
    assert days == list(range(1, 13))


def test_killed_writer_leaves_previous_file_intact(tmp_path):
    home = tmp_path / "h"
    cli_subprocess("--home", home, "teach", "--from-file", "paper-7")
    before = (home / "memory.yaml").read_bytes()
    # A writer that stalls after writing its temp file but before os.replace, then is SIGKILLed.
    writer = textwrap.dedent(
        f"""
        import os, sys, time
        real_replace = os.replace
        def stalled(src, dst):
            print("written", flush=True)
            time.sleep(60)
        os.replace = stalled
        sys.argv = ["breakfast", "--home", {str(home)!r}, "teach", "late", "--items", "juice,glass"]
        from breakfast_cli.command_line.entry import main
        main()
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", writer], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "written"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (home / "memory.yaml").read_bytes() == before
    # the store still works: the stale lock holder is gone, the next write succeeds
    cli_subprocess("--home", home, "teach", "late", "--items", "juice,glass")
    assert "late" in (home / "memory.yaml").read_text()


def test_failed_write_removes_its_temp_file(tmp_path, monkeypatch):
    store = Store(tmp_path / "h")
    with store.locked():
        store.write_text("memory.yaml", "schema_version: 1\nbreakfasts: []\n")

    def boom(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", boom)
    from breakfast_cli.base.errors import BreakfastError

    with pytest.raises(BreakfastError, match="No space left"):
        with store.locked():
            store.write_text("memory.yaml", "garbage")
    assert store.read_text("memory.yaml") == "schema_version: 1\nbreakfasts: []\n"
    assert [p.name for p in store.home.iterdir() if p.suffix == ".tmp"] == []


def test_a_killed_writers_temp_file_is_swept_by_the_next_writer(tmp_path):
    store = Store(tmp_path / "h")
    with store.locked():
        store.write_text("memory.yaml", "schema_version: 1\nbreakfasts: []\n")
    import subprocess

    gone = subprocess.Popen(["true"])
    gone.wait()  # a PID no process has any more
    # what a writer SIGKILLed before os.replace leaves: its name carries the dead writer's PID
    dead = store.home / (temp_prefix("memory.yaml").replace(f"-{os.getpid()}-", f"-{gone.pid}-") + "abc123.tmp")
    dead.write_text("half a file")
    with store.locked():
        store.write_text("stm.json", "{}")
    assert not dead.exists() and store.read_text("memory.yaml") == "schema_version: 1\nbreakfasts: []\n"
