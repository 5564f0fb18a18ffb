"""A rich progress bar for long work on a terminal; silent under --json or when not a terminal."""

from __future__ import annotations

import contextlib


@contextlib.contextmanager
def progress_bar(total: int, label: str, quiet: bool):
    """A rich progress bar on a terminal; nothing when quiet (--json) or not a terminal.

    Yields ``tick(description=None)``: advance by one, and relabel the bar when given."""
    from rich.console import Console

    con = Console()
    if quiet or not con.is_terminal:
        yield lambda description=None: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn, TimeRemainingColumn

    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=con, transient=True) as bar:
        task = bar.add_task(label, total=total)

        def tick(description: str | None = None) -> None:
            bar.update(task, advance=1, **({"description": description} if description else {}))

        yield tick
