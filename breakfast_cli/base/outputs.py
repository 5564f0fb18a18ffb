"""The one writer of every file the program writes (--out, --plot, --captures, a shard, --record,
--video, a layout): never a partial file under the final name, never a special file replaced.

    check_target(path, "--out")            # before any work: a directory, block device, socket, dangling link refused
    write_file(path, text_or_bytes)        # temp file beside it, fsync, os.replace; a device or FIFO: written through
    with staged_file(path) as tmp:         # for libraries that write to a file name (savefig, imwrite, ffmpeg)
        fig.savefig(tmp)
    tmp = staging_path(path); ...; publish(tmp, path)   # the same in two steps (a recording, a video)
    with staged_dir(out) as tmp:           # a directory built beside OUT, moved into place when complete
        ...

Where the path names a character device (/dev/null, /dev/stdout, a terminal) or a FIFO (a
shell's process substitution), the file is opened and written through, never replaced; a FIFO
that no one reads is refused at once (it would block).  A symbolic link is followed: the file
it names is written (replaced, if regular), the link stays.  A file that is created gets the
mode a plain create would (0666 less the umask: the temporary file's own 0600 would hide an
output from its readers); a file that is replaced keeps its mode.  A block device, a socket, a
directory where a file is wanted and a symbolic link that points nowhere are refused.  An
OSError while writing (ENOSPC, EIO, EDQUOT) is one line, ``cannot write PATH: No space left on
device``, and the temporary file is removed; so is it on Ctrl-C and SIGTERM (command_line/entry.py).
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import stat
import tempfile
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import NAME_MAX, PATH_MAX

THROUGH = "through"  # a character device or FIFO: opened and written
REPLACE = "replace"  # a new or regular file: a temporary file renamed onto it


def os_error(path, exc: OSError) -> BreakfastError:
    if exc.errno == errno.ENXIO:
        return BreakfastError(f"cannot write {path}: a FIFO that no one reads")
    return BreakfastError(f"cannot write {path}: {exc.strerror or exc.__class__.__name__}")


def is_devnull(path) -> bool:
    """``path`` is (or links to) the system's null device."""
    try:
        st, null = os.stat(path), os.stat(os.devnull)
    except OSError:
        return False
    return stat.S_ISCHR(st.st_mode) and st.st_rdev == null.st_rdev


def written_through(path) -> bool:
    """``path`` is (or links to) a character device or a FIFO: written through, never replaced."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return stat.S_ISCHR(mode) or stat.S_ISFIFO(mode)


def check_target(path, name: str = "--out", discard_ok: bool = True) -> Path:
    """A file path that may be written: missing, a regular file, a character device or a FIFO
    (or a symbolic link to one of them).  ``discard_ok=False``: regular files only."""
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
    if discard_ok and (stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
        return path
    what = {stat.S_ISCHR: "a character device", stat.S_ISBLK: "a block device", stat.S_ISFIFO: "a FIFO",
            stat.S_ISSOCK: "a socket"}
    kind = next((w for test, w in what.items() if test(st.st_mode)), "not a regular file")
    raise BreakfastError(f"{name} {path} is {kind}, not a regular file: give a file name"
                         + (" (a character device or a FIFO is written through)" if discard_ok else ""))


def final_target(path) -> tuple[str, Path]:
    """How ``path`` is written: (THROUGH, path) for a character device or FIFO, else (REPLACE, the
    file to replace: the path, or the file a symbolic link names)."""
    path = Path(path)
    if written_through(path):
        return THROUGH, path
    return REPLACE, Path(os.path.realpath(path)) if path.is_symlink() else path


def _open_through(path: Path) -> int:
    """A write descriptor on a device or FIFO; O_NONBLOCK so a FIFO without a reader fails (ENXIO)
    at once instead of blocking, then blocking again for the writes."""
    import fcntl

    fd = os.open(path, os.O_WRONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    with contextlib.suppress(OSError):
        fcntl.fcntl(fd, fcntl.F_SETFL, fcntl.fcntl(fd, fcntl.F_GETFL) & ~os.O_NONBLOCK)
    return fd


def _write_through(path: Path, data: bytes | Path) -> None:
    """``data`` (bytes, or a finished file's path) written into a device or FIFO."""
    try:
        fd = _open_through(path)
        try:
            if isinstance(data, Path):
                with open(data, "rb") as src:
                    while chunk := src.read(1 << 20):
                        _write_all(fd, chunk)
            else:
                _write_all(fd, data)
        finally:
            os.close(fd)
    except OSError as exc:
        raise os_error(path, exc) from None


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def staging_path(path, suffix: str | None = None) -> Path:
    """A new, empty, hidden file to build ``path`` in: beside the file it will replace (one
    filesystem, so the rename is atomic), or in the temporary directory for a device or FIFO.
    ``suffix``: what a library needs to see (savefig, ffmpeg pick a format from it)."""
    path = Path(path)
    how, target = final_target(path)
    suffix = path.suffix if suffix is None else suffix
    where = Path(tempfile.gettempdir()) if how == THROUGH else target.absolute().parent
    stem = os.fsencode(target.stem)[:120].decode("utf-8", "ignore")  # room for the marker under NAME_MAX
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{stem}.partial-{os.getpid()}-", suffix=suffix, dir=where)
        os.close(fd)
    except OSError as exc:
        raise os_error(path, exc) from None
    return Path(tmp)


def publish(tmp, path, durable: bool = True) -> int:
    """A finished staged file onto ``path``: written through a device or FIFO (and removed), else
    given its mode (the replaced file's, or the umask's for a new one) and renamed into place.
    Its size in bytes.  The staged file is gone afterwards, whatever happens."""
    tmp, path = Path(tmp), Path(path)
    try:
        size = tmp.stat().st_size
        how, target = final_target(path)
        if how == THROUGH:
            _write_through(path, tmp)
        else:
            os.chmod(tmp, _mode_for(target))
            if durable:
                rename_durably(tmp, target)
                _fsync_dir(target.absolute().parent)
            else:
                os.replace(tmp, target)
        return size
    except OSError as exc:
        raise os_error(path, exc) from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def write_file(path, data, name: str = "--out", durable: bool = True) -> Path:
    """Atomically write ``data`` (str: UTF-8) to ``path``; returns the path written."""
    path = check_target(path, name)
    blob = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if written_through(path):
        _write_through(path, blob)
        return path
    tmp = staging_path(path)
    try:
        with open(tmp, "wb") as fh:
            fh.write(blob)  # publish() fsyncs it before the rename
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise os_error(path, exc) from None
        raise
    publish(tmp, path, durable)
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
    """A temporary path for a library to write ``path`` in; published onto ``path`` (renamed, or
    written through a device or FIFO) when the block ends without an exception, removed
    otherwise.  ``suffix``: what the library needs to see; the default is ``path``'s own."""
    path = check_target(path, name)
    tmp = staging_path(path, path.suffix if suffix is None else suffix)
    try:
        yield tmp
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    publish(tmp, path)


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
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp's 0700 would hide a new --out from its readers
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


def _umask() -> int:
    umask = os.umask(0)  # the one way to read it; set straight back
    os.umask(umask)
    return umask


def _mode_for(target: Path) -> int:
    """The mode a rewritten file keeps: its current one, else what a plain create would give (umask)."""
    try:
        return stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        return 0o666 & ~_umask()


def _fsync_dir(path: Path) -> None:
    """Make the rename itself durable (POSIX); harmless where unsupported."""
    with contextlib.suppress(OSError, AttributeError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def check_path_names(path: Path, name: str) -> None:
    """No NUL, no name over NAME_MAX bytes, no path over PATH_MAX bytes (else OSError deep inside)."""
    text = str(path)
    if "\x00" in text:
        raise BreakfastError(f"{name} must not contain a NUL character")
    if len(os.fsencode(text)) > PATH_MAX:
        raise BreakfastError(f"{name}: the path is longer than {PATH_MAX} bytes")
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise BreakfastError(f"{name}: the name '{part[:24]}...' is longer than {NAME_MAX} bytes")


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _probe_dir(where: Path, name: str, path: Path) -> None:
    """Create and remove a temporary entry in ``where``: the one honest writability test."""
    import tempfile

    try:
        probe = tempfile.mkdtemp(prefix=".breakfast-probe-", dir=where)
        os.rmdir(probe)
    except OSError as exc:
        raise BreakfastError(f"{name} {path}: cannot write in {where} ({exc.strerror or exc})") from None


def check_output_dir(path: Path, name: str) -> Path:
    """A directory that exists or can be created (with its parents), and can be written."""
    path = Path(path)
    check_path_names(path, name)
    if path.exists():
        if not path.is_dir():
            raise BreakfastError(f"{name} {path} exists and is not a directory")
        _probe_dir(path, name, path)
        return path
    base = _nearest_existing(path)
    if not base.is_dir():
        raise BreakfastError(f"{name} {path}: {base} is not a directory")
    _probe_dir(base, name, path)
    return path


def check_output_file(path: Path, name: str) -> Path:
    """A file in an existing, writable directory; not a directory itself."""
    path = Path(path)
    check_path_names(path, name)
    check_target(path, name)  # a directory, block device, socket or dangling link: refused
    parent = path.absolute().parent
    if not parent.is_dir():
        raise BreakfastError(f"{name} {path}: directory {parent} does not exist")
    if os.path.lexists(path):
        try:  # O_NONBLOCK: a FIFO without a reader fails at once instead of blocking
            os.close(os.open(path, os.O_WRONLY | os.O_APPEND | getattr(os, "O_NONBLOCK", 0)))
        except OSError as exc:
            why = "a FIFO that no one reads" if exc.errno == errno.ENXIO else exc.strerror or exc
            raise BreakfastError(f"{name} {path}: cannot write it ({why})") from None
        if written_through(path):
            return path
        parent = Path(os.path.realpath(path)).parent  # the file is replaced by a rename in its directory
    _probe_dir(parent, name, path)
    return path
