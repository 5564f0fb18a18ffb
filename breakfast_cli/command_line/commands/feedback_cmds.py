"""surprise accept | reject, memory rejected: the user's answer to a surprise."""

from __future__ import annotations

from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.text import plural
from breakfast_cli.command_line.support import command, console, emit_json, get_state

WHICH_HELP = "Which pending surprise (its number), when `surprise --count N` proposed several."


def _check_which(which: Optional[int]) -> None:
    if which is not None and which < 1:
        raise BreakfastError(f"--which must be at least 1 (got {which})")


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    from breakfast_cli.command_line.commands.creativity_cmds import surprise_app
    from breakfast_cli.command_line.commands.memory_cmds import memory_app

    @command(surprise_app, "accept")
    def accept(
        ctx: typer.Context,
        name: Optional[str] = typer.Option(None, "--name", help="Name it (default: surprise-N, the first free N)."),
        which: Optional[int] = typer.Option(None, "--which", help=WHICH_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Keep the pending surprise: teach it as a breakfast whose origin is 'surprise'."""
        from breakfast_cli.memory import surprises

        _check_which(which)
        state = get_state(ctx)
        b, day = surprises.accept(state.store, state.catalog, name, which)
        if json_out:
            emit_json({"name": b.name, "items": list(b.items), "origin": b.origin})
            return
        typer.echo(f"accepted: taught '{b.name}': {', '.join(b.items)} (origin: surprise)")
        if day is not None:
            typer.echo(f"day {day}, when the robot set it up, is now logged as '{b.name}' in the STM")

    @command(surprise_app, "reject")
    def reject(
        ctx: typer.Context,
        which: Optional[int] = typer.Option(None, "--which", help=WHICH_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Refuse the pending surprise: `surprise` never proposes it again."""
        from breakfast_cli.memory import surprises

        _check_which(which)
        state = get_state(ctx)
        items = surprises.reject(state.store, state.catalog, which)
        if json_out:
            emit_json({"items": list(items), "rejected": True})
        else:
            typer.echo(f"rejected: {', '.join(items)} will not be proposed again (`breakfast memory rejected` lists it)")

    @command(memory_app, "rejected")
    def rejected(
        ctx: typer.Context,
        forget: Optional[str] = typer.Option(
            None, "--forget", help="Forget one rejected set, by its number or its items (a,b,c): surprise may propose it again."
        ),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """The surprises the user rejected (never proposed again)."""
        from breakfast_cli.memory import surprises

        state = get_state(ctx)
        if forget is not None:
            gone = surprises.forget_rejected(state.store, state.catalog, forget)
            if json_out:
                emit_json({"items": list(gone), "forgotten": True})
            else:
                typer.echo(f"forgot the rejection of {', '.join(gone)}")
            return
        sets = surprises.load(state.store).rejected
        if json_out:
            emit_json(sets)
            return
        if not sets:
            typer.echo(f"no rejected surprises in {state.home}")
            return
        from rich.table import Table

        table = Table(title=f"{plural(len(sets), 'rejected surprise')} (never proposed again)")
        table.add_column("#", justify="right")
        table.add_column("items")
        table.add_column("rejected at", style="dim")
        for i, r in enumerate(sets, 1):
            table.add_row(str(i), ", ".join(r["items"]), r["at"])
        console().print(table)
