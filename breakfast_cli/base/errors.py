"""The error types users see: bad input (a one-line message, exit code 2) and failed tasks (exit 1).

Commands raise BreakfastError; the CLI's command wrapper prints it as
``error: ...`` on stderr and exits 2 (see cli.command).
"""

from __future__ import annotations


class BreakfastError(Exception):
    """Bad input or a broken store file, described in one line."""

    exit_code = 2


class TasksFailed(Exception):
    """Some of a run's tasks raised; the others finished.  Exit code 1, with a summary line
    per failed task (``lines``); nothing is written."""

    exit_code = 1

    def __init__(self, summary: str, lines: list[str]):
        super().__init__(summary)
        self.lines = lines


def twice(values) -> list:
    """The values that occur more than once, sorted: one pass (``names.count(n)`` per name was
    quadratic: a 60,000-object catalog took minutes)."""
    from collections import Counter

    return sorted(v for v, n in Counter(values).items() if n > 1)


def closest(name: str, choices) -> str:
    """A ' (did you mean X?)' hint for a misspelt name, or ''."""
    import difflib

    match = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread (command_line/entry.py) so a run unwinds as it does on
    Ctrl-C: partial recordings, videos and temporary files removed; exit 143 (128 + SIGTERM)."""

    exit_code = 143
