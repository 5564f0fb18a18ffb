"""One output writer for every file the program writes (issue 35): a device or FIFO written
through, never replaced (record layout replaced /dev/null as root); a symbolic link followed
(--video and the layout replaced it); new files and directories get the umask's mode (the
layout was 0600, a new merge --out 0700)."""

from __future__ import annotations

import json
import os
import stat
import threading
from pathlib import Path

import numpy as np
import pytest


def _mark(p):
    st = os.lstat(p)
    return stat.S_IFMT(st.st_mode), st.st_ino, st.st_rdev


def _private_null(tmp_path) -> Path:
    """A null device node of the test's own (root only): a writer that replaces it replaces this
    one, never the system's /dev/null."""
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.stat("/dev/null").st_rdev)
    except (PermissionError, OSError) as exc:
        pytest.skip(f"making a device node needs root ({exc})")
    return node


def test_record_layout_writes_through_a_device_and_a_link_to_one(run, tmp_path):
    link = tmp_path / "to-null"
    null = _private_null(tmp_path)
    link.symlink_to(null)
    for target in (null, link):
        before, real = _mark(target), _mark(os.path.realpath(target))
        run("record", "layout", "--out", target)
        assert _mark(target) == before and _mark(os.path.realpath(target)) == real  # still the device
    assert sorted(p.name for p in tmp_path.iterdir()) == ["null", "to-null"]


def test_a_fifo_with_a_reader_is_written_through(run, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = {}

    def read():
        with open(fifo, "rb") as fh:
            got["data"] = fh.read()

    reader = threading.Thread(target=read)
    reader.start()
    import time

    time.sleep(0.3)  # the reader is blocked in open(): the writer's non-blocking open then succeeds
    run("record", "layout", "--out", fifo)
    reader.join(10)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode) and json.loads(got["data"])["content"]


def test_a_fifo_no_one_reads_is_one_line_not_a_hang(run, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    err = run("record", "layout", "--out", fifo, code=2).stderr
    assert "a FIFO that no one reads" in err and stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_block_device_or_socket_is_refused(tmp_path):
    import socket

    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.base.outputs import check_target

    sock = tmp_path / "sock"
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(sock))
    s.close()
    with pytest.raises(BreakfastError, match="is a socket"):
        check_target(sock)
    block = next((Path(p) for p in ("/dev/loop0", "/dev/sda", "/dev/vda") if os.path.exists(p)
                  and stat.S_ISBLK(os.stat(p).st_mode)), None)
    if block is not None:
        with pytest.raises(BreakfastError, match="is a block device"):
            check_target(block)


def test_record_layout_follows_a_link_and_honours_the_umask(run, tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    os.chmod(real, 0o640)
    link = tmp_path / "layout.json"
    link.symlink_to(real)
    run("record", "layout", "--out", link)
    assert link.is_symlink() and json.loads(real.read_text())["content"]
    assert stat.S_IMODE(os.stat(real).st_mode) == 0o640  # a replaced file keeps its mode
    old = os.umask(0o022)
    try:
        run("record", "layout", "--out", tmp_path / "new.json")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o644  # was 0600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["layout.json", "new.json", "real.json"]


@pytest.mark.parametrize("umask, mode", [(0o022, 0o755), (0o077, 0o700), (0o002, 0o775)])
def test_a_new_staged_directory_gets_the_umask_mode(tmp_path, umask, mode):
    """reproduce merge --out NEW (and every staged directory): the mode mkdir would give."""
    from breakfast_cli.base.outputs import staged_dir

    old = os.umask(umask)
    try:
        with staged_dir(tmp_path / "report") as stage:
            (stage / "results.json").write_text("{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "report").st_mode) == mode


def test_a_gif_video_follows_a_link_and_writes_through_a_device(tmp_path):
    from breakfast_cli.recording.video import GifSink

    frame = np.zeros((8, 8, 3), np.uint8)
    real = tmp_path / "real.gif"
    real.write_bytes(b"old")
    link = tmp_path / "run.gif"
    link.symlink_to(real)
    sink = GifSink(link)
    sink.add(frame)
    assert sink.close() > 0
    assert link.is_symlink() and real.read_bytes().startswith(b"GIF8")
    dev = tmp_path / "to-zero.gif"
    dev.symlink_to("/dev/zero")
    sink = GifSink(dev)
    sink.add(frame)
    sink.close()
    assert dev.is_symlink() and stat.S_ISCHR(os.stat(dev).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["real.gif", "run.gif", "to-zero.gif"]  # no partial left


def test_a_recording_written_through_a_device_leaves_no_partial(tmp_path, monkeypatch):
    """The recorder's partial file for a device lives in the temporary directory and is removed."""
    import tempfile

    from breakfast_cli.recording.files import partial_path, publish_file

    null = _private_null(tmp_path)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    tmp = partial_path(null)
    assert tmp.parent == scratch
    tmp.write_bytes(b"x" * 100)
    assert publish_file(tmp, null) == 100
    assert not tmp.exists() and stat.S_ISCHR(os.lstat(null).st_mode) and list(scratch.iterdir()) == []
