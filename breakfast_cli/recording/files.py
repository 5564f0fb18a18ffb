"""Recording files: the extension, checking a --record path, names, and the optional extra.

    check_record_file(Path("run.mcap"))     # before any work: .mcap, writable, not a directory,
                                            # the [record] extra installed
    check_record_dir(Path("runs"))          # a directory for one recording per setup
    record_name(seed, day) -> "seed-0-day-01.mcap"
    partial_path(path)                      # the hidden file a recording is written in
    publish_file(tmp, path)                 # ... and published onto its name (base/outputs.py)
    require_record()                        # the one-line error naming the extra when missing

A recording appears under its own name only when the run is done: messages go to a hidden
partial file beside it, which is renamed into place at the end (an interrupted run leaves
no file under the final name).
"""

from __future__ import annotations

import os
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

EXTENSION = ".mcap"
RECORD_MISSING = "recordings need the Foxglove SDK and mcap: pip install 'breakfast-cli[record]'"


def require_record() -> None:
    """The Foxglove SDK (writer) and the mcap package (reader), or the one-line error naming the extra."""
    try:
        import foxglove  # noqa: F401
        import mcap  # noqa: F401
    except ImportError:
        raise BreakfastError(RECORD_MISSING) from None


def _check_extension(path: Path, name: str) -> None:
    suffix = Path(path).suffix.lower()
    if suffix != EXTENSION:
        raise BreakfastError(f"{name} {path}: unknown recording format '{suffix or '(none)'}' "
                             f"(give a file ending in {EXTENSION})")


def check_record_file(path: Path, name: str = "--record") -> Path:
    """A recording we can write: not a directory, ends in .mcap, a writable place, the extra installed."""
    from breakfast_cli.base.outputs import check_output_file, check_path_names

    path = Path(path)
    check_path_names(path, name)  # before any stat: a name over 255 bytes is an OSError there
    if path.is_dir():
        check_output_file(path, name)  # "is a directory; give a file name"
    _check_extension(path, name)
    check_output_file(path, name)
    require_record()
    return path


def check_record_dir(path: Path, name: str = "--record") -> Path:
    """A directory for one recording per setup: it exists or can be created, and is writable."""
    from breakfast_cli.base.outputs import check_output_dir, check_path_names

    path = Path(path)
    check_path_names(path, name)
    if path.suffix.lower() == EXTENSION and not path.is_dir():
        raise BreakfastError(f"{name} {path}: give a directory here (one recording per setup goes into it), not a file")
    check_output_dir(path, name)
    require_record()
    return path


def check_record_target(path: Path, kind: str, name: str = "--record") -> Path:
    """cli_support's declared output kinds: "record" (a file) or "record-dir"."""
    return (check_record_file if kind == "record" else check_record_dir)(path, name)


def record_name(seed: int, day: int) -> str:
    return f"seed-{seed}-day-{day:02d}{EXTENSION}"


def partial_path(path: Path) -> Path:
    """The hidden file a recording is built in (base/outputs.staging_path: beside the file it will
    replace, or the one a link names; in the temporary directory for a device or FIFO)."""
    from breakfast_cli.base.outputs import staging_path

    return staging_path(path)


def publish_file(tmp: Path, path: Path) -> int:
    """The finished partial file onto ``path`` through the one output writer (renamed into place,
    or written through a device or FIFO); its size in bytes."""
    from breakfast_cli.base.outputs import publish

    return publish(tmp, path)
