"""The one error type users see: a one-line message and exit code 2.

Commands raise BreakfastError; the CLI's command wrapper prints it as
``error: ...`` on stderr and exits 2 (see cli.command).
"""

from __future__ import annotations


class BreakfastError(Exception):
    """Bad input or a broken store file, described in one line."""

    exit_code = 2


def closest(name: str, choices) -> str:
    """A ' (did you mean X?)' hint for a misspelt name, or ''."""
    import difflib

    match = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""
