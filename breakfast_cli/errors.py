"""The one error type users see: a one-line message and exit code 2."""

from __future__ import annotations

import click


class BreakfastError(click.ClickException):
    """Bad input or a broken store file.  Click prints it as one line, exits 2."""

    exit_code = 2

    def show(self, file=None) -> None:  # noqa: D102 - click's hook
        click.echo(f"error: {self.format_message()}", err=True)


def closest(name: str, choices) -> str:
    """A ' (did you mean X?)' hint for a misspelt name, or ''."""
    import difflib

    match = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.5)
    return f" (did you mean '{match[0]}'?)" if match else ""
