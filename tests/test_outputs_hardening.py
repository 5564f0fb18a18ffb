"""Outputs that never clobber, and no traceback on any input: special files refused before any
work (/dev/null written through where it means discard), the path printed is the path written,
a full disk is one line with no partial file and no new home, a closed or full stdout is one
line, names with control or format characters or undecodable bytes are refused, Ctrl-C at any
moment is exit 130, and the other faults the second fuzz campaign found."""

from __future__ import annotations

import errno
import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import INTERRUPTIBLE, cli_subprocess, snapshot

FETCH_ONLY = """schema_version: 1
breakfasts:
  - {name: banana, items: [banana]}
  - {name: banana-bowl, items: [banana, bowl]}
"""


def _devices():
    return {p: os.stat(p) for p in ("/dev/null", "/dev/full", "/dev/zero") if os.path.exists(p)}


def _same_devices(before) -> bool:
    after = _devices()
    return all(stat.S_ISCHR(after[p].st_mode) and after[p].st_rdev == before[p].st_rdev
               and after[p].st_ino == before[p].st_ino for p in before)


@pytest.fixture
def specials(tmp_path):
    """Things that are not a regular file: a device, a FIFO, links to both, a link to nothing, a directory."""
    d = tmp_path / "specials"
    d.mkdir()
    os.mkfifo(d / "fifo")
    (d / "to-zero").symlink_to("/dev/zero")
    (d / "to-fifo").symlink_to(d / "fifo")
    (d / "nowhere").symlink_to(d / "missing")
    (d / "dir").mkdir()
    return {"device": Path("/dev/full"), "fifo": d / "fifo", "link to a device": d / "to-zero",
            "link to a fifo": d / "to-fifo", "link to nothing": d / "nowhere", "directory": d / "dir"}


FILE_OUTPUTS = [
    ["memory", "export", "--out", "OUT"],
    ["graph", "--out", "OUT"],
    ["graph", "--format", "png", "--out", "OUT"],
    ["reproduce", "stm-sweep", "--seeds", "0..1", "--plot", "OUT"],
    ["reproduce", "creativity-sweep", "--seeds", "0..1", "--samples", "5", "--plot", "OUT"],
]


@pytest.mark.parametrize("kind", ["device", "fifo", "link to a fifo", "link to nothing", "directory"])
@pytest.mark.parametrize("argv", FILE_OUTPUTS, ids=lambda a: " ".join(a[:2]))
def test_a_file_output_that_is_not_a_regular_file_is_refused_before_work(run, taught, specials, argv, kind):
    """A FIFO no one reads, a link to nothing, a directory: refused; /dev/full: written through,
    its ENOSPC one line.  None of them is replaced."""
    target = specials[kind]
    before, devices = os.lstat(target), _devices()
    store = snapshot(taught)
    err = run(*[str(target) if a == "OUT" else a for a in argv], code=2).stderr
    assert "error:" in err
    after = os.lstat(target)
    assert (after.st_mode, after.st_ino) == (before.st_mode, before.st_ino)  # not replaced
    assert _same_devices(devices) and snapshot(taught) == store


def test_a_shard_out_that_is_a_fifo_no_one_reads_is_refused_before_the_run(run, specials, tmp_path):
    preset = tmp_path / "fetch.yaml"
    preset.write_text(FETCH_ONLY)
    devices = _devices()
    for kind in ("fifo", "link to a fifo"):
        err = run("simulate-days", "--sim", "--days", "1", "--preset", preset, "--shard", "1/1", "--out",
                  specials[kind], code=2).stderr
        assert "a FIFO that no one reads" in err
    assert _same_devices(devices) and stat.S_ISFIFO(os.lstat(specials["fifo"]).st_mode)


@pytest.mark.parametrize("kind", ["device", "fifo", "link to a device"])
def test_a_directory_output_that_is_a_special_file_is_refused(run, specials, tmp_path, kind):
    shard = tmp_path / "s.json"
    shard.write_text("{}")
    err = run("reproduce", "merge", shard, "--out", specials[kind], code=2).stderr
    assert "is not a directory" in err
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


@pytest.mark.slow
def test_dev_null_discards_and_stays_the_null_device(run, taught, tmp_path):
    devices = _devices()
    assert "exported 7 breakfasts to /dev/null" in run("memory", "export", "--out", "/dev/null").stdout
    assert run("graph", "--format", "png", "--out", "/dev/null").stdout.strip() == "wrote /dev/null"
    preset = tmp_path / "fetch.yaml"
    preset.write_text(FETCH_ONLY)
    # on an empty store of its own: a preset on the taught one would mix two memories
    run("--home", tmp_path / "empty", "simulate-days", "--sim", "--days", "1", "--preset", preset, "--shard", "1/1",
        "--out", "/dev/null")
    assert _same_devices(devices)


def test_the_path_printed_is_the_path_written(run, taught, tmp_path):
    out = tmp_path / "graph-without-suffix"
    assert run("graph", "--format", "png", "--out", out).stdout.strip() == f"wrote {out}"
    assert out.read_bytes().startswith(b"\x89PNG") and not Path(f"{out}.png").exists()


def test_a_link_to_a_regular_file_is_written_through_and_stays_a_link(run, taught, tmp_path):
    real = tmp_path / "real.yaml"
    real.write_text("old")
    link = tmp_path / "link.yaml"
    link.symlink_to(real)
    run("memory", "export", "--out", link)
    assert link.is_symlink() and "breakfasts" in real.read_text()


# -- a full disk ---------------------------------------------------------------------------------

@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs inside tmp_path, filled up (root only: mount(8)); unmounted afterwards."""
    where = tmp_path / "full"
    where.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(where)],
                                           capture_output=True).returncode != 0:
        pytest.skip("mounting a small tmpfs needs root")
    try:
        fd = os.open(where / "filler", os.O_WRONLY | os.O_CREAT)
        try:
            while True:
                os.write(fd, b"\0" * 4096)
        except OSError as exc:
            assert exc.errno == errno.ENOSPC
        finally:
            os.close(fd)
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)


def _only_filler(where: Path) -> bool:
    return sorted(p.name for p in where.iterdir()) == ["filler"]


@pytest.mark.parametrize("argv", [
    ["memory", "export", "--out", "FULL/m.yaml"],
    ["graph", "--out", "FULL/g.txt"],
    ["graph", "--format", "png", "--out", "FULL/g.png"],
    ["reproduce", "stm-sweep", "--seeds", "0..1", "--days", "6", "--plot", "FULL/p.png"],
], ids=lambda a: " ".join(a[:2]))
def test_a_full_disk_is_one_line_and_no_partial_file(run, taught, full_disk, argv):
    store = snapshot(taught)
    err = run(*[a.replace("FULL", str(full_disk)) for a in argv], code=2).stderr
    assert "No space left on device" in err
    assert _only_filler(full_disk) and snapshot(taught) == store


def test_a_first_write_on_a_full_disk_leaves_no_new_home(run, full_disk):
    home = full_disk / "new" / "home"
    err = run("--home", home, "teach", "x", "--items", "milk,cup", code=2).stderr
    assert "No space left on device" in err
    assert _only_filler(full_disk)


def test_a_full_disk_after_the_simulation_is_one_line(run, full_disk, tmp_path):
    preset = tmp_path / "fetch.yaml"
    preset.write_text(FETCH_ONLY)
    shard = tmp_path / "s.json"
    run("simulate-days", "--sim", "--days", "1", "--preset", preset, "--shard", "1/1", "--out", shard)
    err = run("simulate-days", "--sim", "--days", "1", "--preset", preset, "--shard", "1/1", "--out",
              full_disk / "s.json", code=2).stderr
    assert "No space left on device" in err
    err = run("reproduce", "merge", shard, "--out", full_disk / "report", code=2).stderr
    assert f"cannot write {full_disk / 'report'}" in err and "No space left on device" in err
    assert _only_filler(full_disk)


def test_write_file_on_enospc_keeps_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    from breakfast_cli.base import outputs
    from breakfast_cli.base.errors import BreakfastError

    target = tmp_path / "out.txt"
    target.write_text("old")
    class Full:
        def __init__(self, fh):
            self.fh = fh

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

        def write(self, data):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    import builtins

    real_open = builtins.open
    monkeypatch.setattr(outputs, "open", lambda *a, **kw: Full(real_open(*a, **kw)), raising=False)
    with pytest.raises(BreakfastError, match="No space left on device"):
        outputs.write_file(target, "new")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


# -- stdout closed or full -----------------------------------------------------------------------

def _cli(*args, stdout, preexec_fn=None):
    return subprocess.run([sys.executable, "-m", "breakfast_cli", *map(str, args)], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, preexec_fn=preexec_fn)


def _no_traceback(proc):
    assert "Traceback" not in proc.stderr, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    return lines[0]


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_help_and_json_on_a_full_stdout_are_one_line(tmp_path):
    with open("/dev/full", "w") as full:
        proc = _cli("--help", stdout=full)
        assert proc.returncode == 1 and "cannot write to standard output" in _no_traceback(proc)
        proc = _cli("--home", tmp_path / "h", "teach", "x", "--items", "milk,cup", "--json", stdout=full)
        assert proc.returncode == 1
        assert "the store's change was committed" in _no_traceback(proc)


def test_a_closed_stdout_is_one_line_saying_whether_the_store_changed(tmp_path):
    home = tmp_path / "h"
    proc = _cli("--home", home, "teach", "x", "--items", "milk,cup", "--json", stdout=subprocess.DEVNULL,
                preexec_fn=lambda: os.close(1))
    assert proc.returncode == 1 and "the store's change was committed" in _no_traceback(proc)
    proc = _cli("--home", home, "memory", "list", "--json", stdout=subprocess.DEVNULL, preexec_fn=lambda: os.close(1))
    assert proc.returncode == 1 and "nothing was changed in the store" in _no_traceback(proc)
    assert "x" in cli_subprocess("--home", home, "memory", "list").stdout


# -- Ctrl-C ----------------------------------------------------------------------------------------

# A Ctrl-C that lands while a module is being imported (typer's set-up, the commands' registration),
# made exact: the child signals itself when the import starts.  (Before Python's own site module is
# loaded no program's code runs; that is the interpreter's, not breakfast's.)
SIGINT_ON_IMPORT = """
import builtins, os, signal, sys
real, target = builtins.__import__, sys.argv.pop(1)
def imp(name, *a, **kw):
    if name == target:
        builtins.__import__ = real
        os.kill(os.getpid(), signal.SIGINT)
    return real(name, *a, **kw)
builtins.__import__ = imp
from breakfast_cli.command_line.entry import main
sys.argv[0] = "breakfast"
main()
"""


@pytest.mark.parametrize("module", ["typer", "breakfast_cli.command_line.app", "breakfast_cli.command_line.commands.memory_cmds",
                                    "breakfast_cli.memory"])
def test_ctrl_c_while_starting_is_exit_130_without_a_traceback(tmp_path, module):
    proc = subprocess.run([sys.executable, "-c", SIGINT_ON_IMPORT, module, "--home", str(tmp_path / "h"), "memory",
                           "list"], capture_output=True, text=True, timeout=60, **INTERRUPTIBLE)
    assert proc.returncode == 130 and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.strip() == "interrupted"


def test_ctrl_c_during_work_is_exit_130_and_leaves_the_store_loadable(run, taught):
    proc = subprocess.Popen([sys.executable, "-m", "breakfast_cli", "--home", str(taught), "reproduce",
                             "creativity", "--seeds", "0..9999", "--samples", "1000000"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **INTERRUPTIBLE)
    time.sleep(3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "Traceback" not in err
    assert len(json.loads(run("--home", taught, "memory", "list", "--json").stdout)) == 7


# -- names -----------------------------------------------------------------------------------------

BAD_NAMES = ["bad\udcffname", "\udcff", "a\x7fb", "a\x85b", "a\u2028b", "a\u2029b", "a\u202eb", "\u200d", "a\u200bb",
             "a\ufeffb"]


@pytest.mark.parametrize("name", BAD_NAMES, ids=lambda n: n.encode("unicode_escape", "backslashreplace").decode())
def test_names_with_control_or_format_characters_or_bad_bytes_are_refused(run, taught, name):
    store = snapshot(taught)
    err = run("teach", name, "--items", "juice,glass", code=2).stderr
    assert "control or format characters" in err
    err = run("surprise", "accept", "--name", name, code=2).stderr
    assert err.startswith("error:")
    assert snapshot(taught) == store


def test_an_argument_that_is_not_utf8_is_one_line_from_a_real_process(tmp_path):
    home = os.fsencode(str(tmp_path / "h"))
    proc = subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", home, "teach", b"bad\xffname", "--items",
                           "milk"], capture_output=True)
    assert proc.returncode == 2 and b"Traceback" not in proc.stderr
    assert b"bad\\xffname" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    proc = subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", home, "teach", "z", "--items",
                           b"mi\xffk"], capture_output=True)
    assert proc.returncode == 2 and b"Traceback" not in proc.stderr


# -- the other faults ------------------------------------------------------------------------------

def test_breakfast_home_with_a_component_over_255_bytes_is_one_line(run, monkeypatch, tmp_path):
    monkeypatch.setenv("BREAKFAST_HOME", str(tmp_path / ("x" * 300)))
    assert "$BREAKFAST_HOME: the name" in run("memory", "list", code=2).stderr


def test_a_4300_digit_day_in_stm_json_is_one_line(run, taught):
    run("eat", "fruit-plate")
    path = taught / "stm.json"
    doc = json.loads(path.read_text())
    path.write_text(path.read_text().replace(f'"day": {doc["days"][0]["day"]}', '"day": ' + "9" * 4300))
    for argv in (["stm", "show"], ["serve"], ["eat", "fruit-plate"]):
        assert "'day' must be an integer" in run(*argv, code=2).stderr


@pytest.mark.parametrize("video, message", [("x.gif\n", "unknown video format"), ("v" * 296 + ".gif", "longer than 255")])
def test_odd_video_names_are_one_line(run, taught, tmp_path, video, message):
    assert message in run("serve", "fruit-plate", "--sim", "--video", tmp_path / video, code=2).stderr


def test_an_unwritable_texture_cache_with_its_fallback_blocked_is_one_line(run, monkeypatch, tmp_path):
    import tempfile

    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    monkeypatch.setenv("BREAKFAST_CACHE", str(blocker))  # cache_dir() is a-file/textures: cannot be made
    monkeypatch.setattr(tempfile, "gettempdir", lambda: str(blocker))  # and so is the fallback
    err = run("capture", "--views", "1", "--out", tmp_path / "cap", code=2).stderr
    assert "cannot write the label texture" in err and "BREAKFAST_CACHE" in err
    assert not (tmp_path / "cap").exists()


def test_export_into_a_link_to_an_empty_directory_and_a_second_export_racing_in(run, tmp_path):
    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.synthetic.export import _publish

    target = tmp_path / "empty"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    run("perception", "export", "--images", "1", "--format", "coco", "--out", link)
    assert link.is_symlink() and (target / "export.json").is_file()
    # another export filled OUT between the check and the rename: one line, this export's files removed
    staged = tmp_path / ".staged"
    staged.mkdir()
    with pytest.raises(BreakfastError, match="did another export write it meanwhile"):
        _publish(staged, link)
