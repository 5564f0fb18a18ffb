"""The knowledge store: a home directory of plain files.

Home: ``--home`` > ``$BREAKFAST_HOME`` > the platform's user data dir.
Every write is atomic (temp file in the same dir, fsync, os.replace) and done
under a cross-process lock on ``<home>/.lock``, so concurrent commands never
lose an update and a killed writer leaves the previous file intact.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import socket
import tempfile
import time
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.outputs import _fsync_dir, _mode_for, check_path_names

ENV_HOME = "BREAKFAST_HOME"
LOCK_TIMEOUT_S = 60
STALE_S = 600  # a store write's temporary file older than this belongs to a dead writer
_HOST = hashlib.sha1(socket.gethostname().encode("utf-8", "replace")).hexdigest()[:8]
# .memory.yaml.w-<host>-<pid>-<random>.tmp: what write_text makes; its writer's host and PID
_OWNED = re.compile(r"\..+\.w-(?P<host>[0-9a-f]{8})-(?P<pid>[0-9]{1,10})-[a-z0-9_]+\.tmp")
_LEGACY = re.compile(r"\.[^.].*\.[a-z0-9_]{8}\.tmp")  # mkstemp's name before the writer was named


def temp_prefix(name: str) -> str:
    """The name a store write's temporary file starts with: the file, this host, this process."""
    return f".{name}.w-{_HOST}-{os.getpid()}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # another user's process (or no such number): not ours to judge dead
    return True


_COMMITS = [0]  # store files replaced by this process (the CLI says so when stdout fails afterwards)


def committed_writes() -> int:
    return _COMMITS[0]


def default_home() -> Path:
    env = os.environ.get(ENV_HOME)
    if env:
        check_path_names(Path(env), f"${ENV_HOME}")  # as --home is: a NUL or a name over 255 bytes is one line
        return Path(env)
    import platformdirs

    return Path(platformdirs.user_data_dir("breakfast-cli", appauthor=False))


class Store:
    def __init__(self, home: Path | str, durable: bool = True):
        self.home = Path(home).expanduser()
        # durable=False: a temporary store (a protocol's scratch copy) skips the fsyncs, which are
        # most of a write's time on a busy disk; atomicity (rename) and the lock stay
        self.durable = durable
        self._depth = 0  # re-entrant: a command may hold the lock around library calls that take it too
        # called once, inside the lock, before the first write (the CLI records the household there)
        self.before_first_write = None

    def path(self, name: str) -> Path:
        return self.home / name

    def _ensure_home(self) -> list[Path]:
        """Create the home if need be; returns the directories this call created (outermost first)."""
        self.check_home()
        created = []
        p = self.home.absolute()
        while not os.path.lexists(p) and p != p.parent:
            created.insert(0, p)
            p = p.parent
        try:
            self.home.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BreakfastError(f"cannot create home {self.home}: {exc.strerror or exc}") from None
        if not os.access(self.home, os.W_OK | os.X_OK):
            raise BreakfastError(f"home {self.home} is not writable")
        return created

    def _remove_new_home(self, created: list[Path]) -> None:
        """A home made by a command whose writes all failed is taken away again (its lock file too,
        while the lock is still held): a failed first write leaves no empty home behind."""
        with contextlib.suppress(OSError):
            if {p.name for p in self.home.iterdir()} <= {".lock"}:
                (self.home / ".lock").unlink(missing_ok=True)
                for d in reversed(created):
                    d.rmdir()

    @contextlib.contextmanager
    def locked(self):
        """Hold the store's cross-process write lock (read-modify-write goes inside)."""
        from filelock import FileLock, Timeout

        if self._depth:
            self._depth += 1
            try:
                yield self
            finally:
                self._depth -= 1
            return
        created = self._ensure_home()
        lock = FileLock(str(self.home / ".lock"))
        try:
            lock.acquire(timeout=LOCK_TIMEOUT_S)
        except Timeout:
            raise BreakfastError(f"{self.home} is locked by another breakfast command; try again") from None
        except OSError as exc:
            raise BreakfastError(f"cannot lock home {self.home}: {exc.strerror or exc}") from None
        self._depth = 1
        self._sweep_dead_temps()
        commits = _COMMITS[0]
        try:
            yield self
        finally:
            self._depth = 0
            if created and _COMMITS[0] == commits:
                self._remove_new_home(created)
            lock.release()

    def _sweep_dead_temps(self) -> None:
        """Remove the temporary files of writers that died (killed mid-write), and only those: a
        temporary file is named by its writer (:func:`temp_prefix`: this host and its PID), so one
        is stale when that process is gone, or when it is older than STALE_S (a store write takes
        milliseconds; a PID reused or a home shared across hosts is covered by age).  The study
        log writes through this store under its own lock, not this one: its live temporary file
        must survive a lock holder's sweep (issue 35: it was deleted, and its write failed)."""
        now = time.time()
        with contextlib.suppress(OSError):
            for p in self.home.glob(".*.tmp"):
                owned, legacy = _OWNED.fullmatch(p.name), _LEGACY.fullmatch(p.name)
                if owned is None and legacy is None:
                    continue  # not a store writer's: never ours to remove
                try:
                    age = now - p.lstat().st_mtime
                except OSError:
                    continue
                dead = owned is not None and owned["host"] == _HOST and not _alive(int(owned["pid"]))
                if dead or age > STALE_S:
                    with contextlib.suppress(OSError):
                        p.unlink()

    def check_home(self) -> None:
        """A home that exists is a directory: a regular file, a FIFO or /dev/null named as the home
        is one line, not an empty store (whose next write would fail, or whose memory reads as none)."""
        if os.path.lexists(self.home) and not self.home.is_dir():
            what = "a symbolic link that leads nowhere" if not self.home.exists() else "not a directory"
            raise BreakfastError(f"home {self.home} exists and is {what}")

    def read_text(self, name: str, limits=None) -> str | None:
        """A store file's text, or None when it does not exist yet (read through yamlio's limits)."""
        from breakfast_cli.base.yamlio import DEFAULT_LIMITS, read_text

        self.check_home()
        return read_text(self.path(name), limits or DEFAULT_LIMITS, missing_ok=True)

    def read_json(self, name: str):
        from breakfast_cli.base.yamlio import STORE_LOG_LIMITS, parse_json

        text = self.read_text(name, STORE_LOG_LIMITS)
        return None if text is None else parse_json(text, str(self.path(name)), STORE_LOG_LIMITS)

    def write_text(self, name: str, text: str) -> None:
        """Atomically replace a store file (call inside ``locked()``)."""
        self._ensure_home()
        if self.before_first_write is not None:
            hook, self.before_first_write = self.before_first_write, None
            hook(self)
        target = self.path(name)
        try:
            fd, tmp = tempfile.mkstemp(prefix=temp_prefix(name), suffix=".tmp", dir=self.home)
        except OSError as exc:
            raise BreakfastError(f"cannot write in {self.home}: {exc.strerror or exc}") from None
        try:
            with contextlib.suppress(OSError, AttributeError):  # mkstemp makes 0600: keep the file's own mode
                os.fchmod(fd, _mode_for(target))
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
                fh.flush()
                if self.durable:
                    os.fsync(fh.fileno())
            os.replace(tmp, target)
            _COMMITS[0] += 1
        except BaseException as exc:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            if isinstance(exc, OSError):
                raise BreakfastError(f"cannot write {target}: {exc.strerror or exc}") from None
            raise
        if self.durable:
            _fsync_dir(self.home)

    def write_json(self, name: str, data) -> None:
        self.write_text(name, json.dumps(data, indent=1) + "\n")



