"""Writing the files and directories a user names (--out, --plot, --captures, a shard): never a
partial file under the final name, never replacing what is not a regular file.

    check_target(path, "--out")            # before any work: a special file or a directory is refused
    write_file(path, text_or_bytes)        # temp file beside it, fsync, os.replace; /dev/null: written through
    with staged_file(path) as tmp:         # for libraries that write to a file name (savefig, imwrite)
        fig.savefig(tmp)
    with staged_dir(out) as tmp:           # a directory built beside OUT, moved into place when complete
        ...

/dev/null is the one special file accepted, where a command is told to discard its output: it
is opened and written through, never replaced.  Every other character or block device, FIFO
or socket (or a symbolic link to one) is refused, as is a directory where a file is wanted and
a symbolic link that points nowhere.  A symbolic link to a regular file is followed: the file it
names is replaced, the link stays.  An OSError while writing (ENOSPC, EIO, EDQUOT) is one line,
``cannot write PATH: No space left on device``, and the temporary file is removed.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
from pathlib import Path

from breakfast_cli.errors import BreakfastError
from breakfast_cli.store import _fsync_dir, _mode_for  # one rule for the store's writes and these


def os_error(path, exc: OSError) -> BreakfastError:
    return BreakfastError(f"cannot write {path}: {exc.strerror or exc.__class__.__name__}")


def is_devnull(path) -> bool:
    """``path`` is (or links to) the system's null device."""
    try:
        st, null = os.stat(path), os.stat(os.devnull)
    except OSError:
        return False
    return stat.S_ISCHR(st.st_mode) and st.st_rdev == null.st_rdev


def check_target(path, name: str = "--out", discard_ok: bool = True) -> Path:
    """A file path that may be written: missing, a regular file (or a link to one), or /dev/null."""
    path = Path(path)
    if not os.path.lexists(path):
        return path
    try:
        st = os.stat(path)
    except OSError as exc:  # a dangling or looping link
        raise BreakfastError(f"{name} {path}: a symbolic link that leads nowhere ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise BreakfastError(f"{name} {path} is a directory; give a file name")
    if stat.S_ISREG(st.st_mode):
        return path
    if discard_ok and is_devnull(path):
        return path
    what = {stat.S_ISCHR: "a character device", stat.S_ISBLK: "a block device", stat.S_ISFIFO: "a FIFO",
            stat.S_ISSOCK: "a socket"}
    kind = next((w for test, w in what.items() if test(st.st_mode)), "not a regular file")
    raise BreakfastError(f"{name} {path} is {kind}, not a regular file: give a file name"
                         + (" (/dev/null discards)" if discard_ok else ""))


def _write_through(path: Path, data: bytes) -> None:
    try:
        with open(path, "wb") as fh:  # /dev/null: opened for writing, never replaced
            fh.write(data)
    except OSError as exc:
        raise os_error(path, exc) from None


def write_file(path, data, name: str = "--out", durable: bool = True) -> Path:
    """Atomically write ``data`` (str: UTF-8) to ``path``; returns the path written."""
    path = check_target(path, name)
    blob = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if is_devnull(path):
        _write_through(path, blob)
        return path
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=".tmp", dir=target.absolute().parent)
    except OSError as exc:
        raise os_error(path, exc) from None
    try:
        with contextlib.suppress(OSError):
            os.fchmod(fd, _mode_for(target))  # mkstemp's 0600 would hide an output from its readers
        with os.fdopen(fd, "wb") as fh:
            fh.write(blob)
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise os_error(path, exc) from None
        raise
    if durable:
        _fsync_dir(target.absolute().parent)
    return path


def rename_durably(tmp: Path, target: Path) -> None:
    """A finished temporary file's data on disk (fsync), then renamed onto ``target`` in one step."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, target)


@contextlib.contextmanager
def staged_file(path, name: str = "--out", suffix: str | None = None):
    """A temporary path beside ``path`` for a library to write; renamed onto ``path`` when the
    block ends without an exception (removed otherwise).  For /dev/null the file is written
    through to it and removed.  ``suffix``: what the library needs to see (savefig picks the
    format from it); the default is ``path``'s own."""
    path = check_target(path, name)
    suffix = path.suffix if suffix is None else suffix
    devnull = is_devnull(path)
    target = Path(os.path.realpath(path)) if path.is_symlink() and not devnull else path
    where = Path(tempfile.gettempdir()) if devnull else target.absolute().parent
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name[:200]}.", suffix=f".tmp{suffix}", dir=where)
        os.close(fd)
    except OSError as exc:
        raise os_error(path, exc) from None
    try:
        yield Path(tmp)
        if devnull:
            _write_through(path, Path(tmp).read_bytes())
        else:
            with contextlib.suppress(OSError):
                os.chmod(tmp, _mode_for(target))
            rename_durably(Path(tmp), target)
    except OSError as exc:
        raise os_error(path, exc) from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


@contextlib.contextmanager
def staged_dir(out, name: str = "--out"):
    """A directory built beside ``out`` and moved into place when the block ends cleanly: when
    ``out`` does not exist it is one rename; when it does, each top-level entry built replaces
    its namesake (one rename each; the old one is removed after), and the rest of ``out`` stays.
    On an exception the staging directory is removed and ``out`` is as it was."""
    out = Path(out)
    parent = Path(os.path.realpath(out)).parent  # beside where OUT (or the directory it links to) is: one filesystem
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name[:200]}.", suffix=".tmp", dir=parent))
    except OSError as exc:
        raise os_error(out, exc) from None
    try:
        yield tmp
        _publish(tmp, out)
    except OSError as exc:
        raise os_error(out, exc) from None
    except BreakfastError as exc:  # a write inside: name the file where it was going, not the staging copy
        raise BreakfastError(str(exc).replace(str(tmp), str(out))) from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _publish(tmp: Path, out: Path) -> None:
    if not os.path.lexists(out):
        os.rename(tmp, out)
        tmp.mkdir()  # for the caller's cleanup, which removes it again
        return
    real = Path(os.path.realpath(out))
    if not real.is_dir():
        raise BreakfastError(f"{out} exists and is not a directory")
    old = Path(tempfile.mkdtemp(prefix=".old.", dir=tmp))
    for entry in sorted(tmp.iterdir()):
        if entry == old:
            continue
        dest = real / entry.name
        if os.path.lexists(dest) and (dest.is_dir() and not dest.is_symlink()):
            os.rename(dest, old / entry.name)  # a directory cannot be replaced in one rename: move it aside
        os.replace(entry, dest)
    _fsync_dir(real)


def save_figure(fig, path, name: str = "--out", dpi: int = 110, fmt: str | None = None) -> Path:
    """A matplotlib figure written to exactly ``path`` (in ``fmt``, else the suffix's format, else
    PNG: no '.png' appended behind the user's back), through a staged file."""
    path = Path(path)
    fmt = fmt or path.suffix.lower().lstrip(".")
    if fmt not in fig.canvas.get_supported_filetypes():
        fmt = "png"
    with staged_file(path, name, suffix="." + fmt) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt)
    return path


def publish_files(src: Path, dest: Path, name: str = "--captures") -> list[Path]:
    """Copy every file under ``src`` into ``dest`` (same relative paths), each one atomically: a
    full disk is one line and no picture is ever half written under its name."""
    dest = Path(dest)
    written = []
    made = not os.path.lexists(dest)
    try:
        dest.mkdir(parents=True, exist_ok=True)
        for p in sorted(Path(src).rglob("*")):
            target = dest / p.relative_to(src)
            if p.is_dir():
                target.mkdir(parents=True, exist_ok=True)
            elif p.is_file():
                written.append(write_file(target, p.read_bytes(), name, durable=False))
    except (OSError, BreakfastError) as exc:
        if made and not written:  # nothing got in: take away the directory this call made
            with contextlib.suppress(OSError):
                shutil.rmtree(dest) if not any(dest.rglob("*.*")) else None
        if isinstance(exc, BreakfastError):
            raise
        raise os_error(dest, exc) from None
    return written
