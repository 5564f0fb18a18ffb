"""The `breakfast` executable's first frame: what no command can handle itself.

* **Ctrl-C at any moment**, the first tenth of a second included (while typer and the commands
  are imported), ends with exit 130 and one line, never a KeyboardInterrupt traceback.  Work
  already under way unwinds as an exception does: atomic writes remove their temporary files.
  **SIGTERM** does the same (base.errors.Terminated, a KeyboardInterrupt) and ends with 143.
* **A standard output that is closed, full or a broken pipe** ends the command with exit 1 and
  one line on stderr saying whether the store was changed, never a traceback (and never the
  interpreter's own exit 120 at shutdown).
* **Paths that are not UTF-8** (as Linux allows) print as the bytes they are.

Nothing heavy is imported before the guards are in place.
"""

from __future__ import annotations

import os
import signal
import sys

INTERRUPTED = 130  # 128 + SIGINT, what shells report for a Ctrl-C
TERMINATED = 143  # 128 + SIGTERM


class StdoutGone(Exception):
    """Standard output cannot be written (closed, a full device, a reader that went away).
    Not an OSError: no library on the way up mistakes it for one of its own."""

    def __init__(self, exc: OSError | None):
        super().__init__(exc.strerror if exc is not None and exc.strerror else "closed")


class _GuardedStdout:
    """sys.stdout, with a failed write or flush raised as StdoutGone."""

    def __init__(self, real):
        self._real = real

    def write(self, text):
        if self._real is None:
            raise StdoutGone(None)
        try:
            return self._real.write(text)
        except OSError as exc:
            raise StdoutGone(exc) from None

    def flush(self):
        if self._real is None:
            return
        try:
            self._real.flush()
        except OSError as exc:
            raise StdoutGone(exc) from None

    def isatty(self) -> bool:
        return bool(self._real is not None and self._real.isatty())

    def __getattr__(self, name):
        if self._real is None:
            raise AttributeError(name)
        return getattr(self._real, name)


def _silence_stdout() -> None:
    """Point fd 1 at /dev/null so the interpreter's last flush of what is buffered succeeds quietly."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)
    except OSError:
        pass
    real = getattr(sys.stdout, "_real", sys.stdout)
    sys.stdout = real if real is not None else open(os.devnull, "w")


def _say(line: str) -> None:
    try:
        sys.stderr.write(line + "\n")
        sys.stderr.flush()
    except (OSError, ValueError, AttributeError):
        pass


def _store_note() -> str:
    from breakfast_cli.memory.store import committed_writes

    n = committed_writes()
    return "the store's change was committed" if n else "nothing was changed in the store"


def _interrupted(exc: BaseException | None = None) -> int:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C while we leave changes nothing
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    terminated = getattr(exc, "exit_code", None) == TERMINATED
    _say("terminated" if terminated else "interrupted")
    return TERMINATED if terminated else INTERRUPTED


_MAIN_PID = os.getpid()


def _terminate(signum, frame) -> None:
    """SIGTERM in the command's process: unwind as Ctrl-C does.  In a child forked from it (a
    worker pool's process) the default: its parent is the one that cleans up."""
    if os.getpid() != _MAIN_PID:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGTERM)
        return
    from breakfast_cli.base.errors import Terminated

    raise Terminated()


def _streams() -> None:
    for stream, errors in ((sys.stdout, "surrogateescape"), (sys.stderr, "backslashreplace")):
        if stream is not None and hasattr(stream, "reconfigure"):
            try:
                stream.reconfigure(errors=errors)
            except (OSError, ValueError):
                pass
    sys.stdout = _GuardedStdout(sys.stdout)


def main() -> None:
    code: int | str | None = 0
    try:
        from breakfast_cli.base.numerics import reexec_pinned

        reexec_pinned()  # libm's code is chosen when a process starts: start again with it pinned (base/numerics)
        global _MAIN_PID
        _MAIN_PID = os.getpid()
        signal.signal(signal.SIGTERM, _terminate)
        _streams()
        from breakfast_cli.command_line.app import app  # typer's set-up: a Ctrl-C here is still one line and 130

        try:
            app(prog_name="breakfast")
        except SystemExit as exc:
            code = exc.code
        sys.stdout.flush()  # a full device is found here, not by the interpreter at exit
    except KeyboardInterrupt as exc:
        code = _interrupted(exc)
        _silence_stdout()
    except StdoutGone as exc:
        _say(f"error: cannot write to standard output ({exc}); {_store_note()}")
        code = 1
        _silence_stdout()
    if isinstance(code, str):
        _say(code)
        code = 1
    try:
        sys.exit(code)
    except KeyboardInterrupt:
        os._exit(INTERRUPTED)


if __name__ == "__main__":
    main()
