"""Every reader refuses what it does not know, and says no more of a file than our own keys
(issue 35): unknown top-level keys are an error with "did you mean" on every store file, a
foreign file's contents never reach an error, every value has a range, a home that is not a
directory is no empty store, and a store-lock holder removes only the temporary files of dead
writers (it removed the study log writer's, and lines were lost)."""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time

import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.memory.store import STALE_S, Store, temp_prefix

SECRET = "s3cr3t-hash-value"


def _foreign_yaml(tmp_path):
    """A file that is not ours but parses as a YAML mapping (as /etc/shadow-like files can)."""
    f = tmp_path / "shadow"
    f.write_text(f'root: "$6${SECRET}"\n_apt: "*:20228:0:99999:7:::"\nnobody: "{SECRET}:1"\n')
    return f


@pytest.mark.parametrize("how", ["--catalog", "BREAKFAST_CATALOG", "--scene", "BREAKFAST_SCENE"])
def test_an_error_never_prints_a_foreign_files_contents(run, tmp_path, monkeypatch, how):
    secret = _foreign_yaml(tmp_path)
    command = ["household", "update"]  # reads the catalog and the scene, and writes nothing when they fail
    if how.startswith("--"):
        args = [how, secret, *command]
    else:
        monkeypatch.setenv(how, str(secret))
        args = command
    err = run(*args, code=2).stderr
    assert str(secret) in err and "unknown" in err
    for leak in (SECRET, "root", "_apt", "nobody", "20228"):
        assert leak not in err.replace(str(secret), ""), err


def test_etc_shadow_as_the_catalog_names_the_file_not_its_lines(run, monkeypatch):
    if not os.access("/etc/shadow", os.R_OK):
        pytest.skip("/etc/shadow is not readable here")
    monkeypatch.setenv("BREAKFAST_CATALOG", "/etc/shadow")
    err = run("memory", "list", code=2).stderr
    assert "/etc/shadow" in err and ":*:" not in err and "root" not in err, err


@pytest.mark.parametrize("key", ["breakfast", "Breakfasts", "breakfasts_"])
def test_a_misspelt_key_in_memory_yaml_is_an_error_not_an_empty_memory(run, home, key):
    home.mkdir()
    text = f"schema_version: 1\n{key}:\n  - {{name: cereal, items: [cereal, milk, bowl, spoon]}}\n"
    (home / "memory.yaml").write_text(text)
    err = run("memory", "list", code=2).stderr
    assert "memory.yaml: an unknown top-level key (did you mean 'breakfasts'?)" in err
    run("teach", "toast", "--items", "bread,butter", code=2)  # the next teach must not rewrite it away
    assert (home / "memory.yaml").read_text() == text


@pytest.mark.parametrize("name, text, nearest", [
    ("stm.json", '{"schema_version": 1, "k": 5, "day": []}', "days"),
    ("surprises.json", '{"schema_version": 1, "pending": [], "rejectd": []}', "rejected"),
    ("calibration.yaml", "schema_version: 1\nrobot_sed: 0\n", "robot_seed"),
    ("household.json", '{"schema_version": 1, "catalogue": {"path": "x"}}', "catalog"),
])
def test_every_store_file_refuses_an_unknown_top_level_key(tmp_path, name, text, nearest):
    from breakfast_cli.house.household import read_record
    from breakfast_cli.memory import calibration_file, stm, surprises

    store = Store(tmp_path / "h")
    store.home.mkdir()
    (store.home / name).write_text(text)
    read = {"stm.json": stm.load, "surprises.json": surprises.load, "household.json": read_record,
            "calibration.yaml": lambda s: calibration_file.load_correction(s, 0)}[name]
    with pytest.raises(BreakfastError, match=f"did you mean '{nearest}'") as exc:
        read(store)
    assert str(store.home / name) in str(exc.value)


@pytest.mark.parametrize("k", [10**30, 366, 0, -1, 2.5, True])
def test_the_stm_window_in_stm_json_has_a_range(run, home, k):
    home.mkdir()
    (home / "stm.json").write_text(json.dumps({"schema_version": 1, "k": k, "days": []}))
    assert "k must be a whole number of days from 1 to 365" in run("stm", "show", code=2).stderr


@pytest.mark.parametrize("make", ["file", "fifo", "devnull"])
def test_memory_list_refuses_a_home_that_is_not_a_directory(run, tmp_path, make):
    home = tmp_path / "home-file"
    if make == "file":
        home.write_text("")
    elif make == "fifo":
        os.mkfifo(home)
    else:
        home = "/dev/null"
    err = run("--home", home, "memory", "list", code=2).stderr
    assert f"home {home} exists and is not a directory" in err


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def test_the_lock_holder_removes_only_dead_writers_temp_files(tmp_path):
    store = Store(tmp_path / "h")
    store.home.mkdir()
    live = store.home / (temp_prefix("gui_log.jsonl") + "live1.tmp")  # this process: alive, writing
    live.write_text("a line being written")
    dead = store.home / (temp_prefix("memory.yaml").replace(f"-{os.getpid()}-", f"-{_dead_pid()}-") + "x.tmp")
    dead.write_text("half")
    old = store.home / ".stm.json.abcd1234.tmp"  # an older version's name, from long ago
    old.write_text("half")
    os.utime(old, (time.time() - STALE_S - 5,) * 2)
    mine = store.home / ".notes.tmp"  # not a store writer's at all
    mine.write_text("the user's")
    with store.locked():
        pass
    assert live.exists() and mine.exists() and not dead.exists() and not old.exists()


def test_concurrent_log_lines_survive_store_writers(tmp_path):
    """The study log appends (its own lock) while other writers take the store's lock over and
    over: every line is there and no append fails (a lock holder deleted the log's temp file)."""
    from breakfast_cli.gui.study_log import StudyLog

    home = tmp_path / "h"
    log = StudyLog(home)
    store = Store(home)
    stop, errors = threading.Event(), []

    def churn():
        while not stop.is_set():
            s = Store(home)
            with s.locked():
                s.write_text("stm.json", '{"schema_version": 1, "k": 5, "days": []}\n')

    def append(i):
        own = StudyLog(home)  # a log writer each, as separate server processes would be
        try:
            for j in range(15):
                own.event("bring", {"name": f"b{i}-{j}"})
        except Exception as exc:  # noqa: BLE001 - collected for the assertion
            errors.append(exc)

    churners = [threading.Thread(target=churn) for _ in range(2)]
    writers = [threading.Thread(target=append, args=(i,)) for i in range(4)]
    for t in churners + writers:
        t.start()
    for t in writers:
        t.join(120)
    stop.set()
    for t in churners:
        t.join(30)
    assert not errors, errors[:3]
    names = sorted(e["inputs"]["name"] for e in log.entries())
    assert names == sorted(f"b{i}-{j}" for i in range(4) for j in range(15))
    assert store.read_text("stm.json") is not None
