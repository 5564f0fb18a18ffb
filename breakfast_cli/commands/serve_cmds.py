"""serve and simulate-days."""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.cli_support import command, console, emit_json, get_state

REASON_TEXT = {"requested": "as requested", "least-eaten": "least eaten in the last {k} days"}


def _print_served(served, k: int) -> None:
    from rich.table import Table

    out = console()
    why = REASON_TEXT[served.reason].format(k=k)
    out.print(f"[bold]day {served.day}[/bold]: serving [bold]{served.breakfast}[/bold] ({why}): {', '.join(served.items)}")
    table = Table(title="task plan")
    table.add_column("#", justify="right")
    table.add_column("step")
    for i, step in enumerate(served.plan, 1):
        table.add_row(str(i), step.describe())
    out.print(table)


@contextlib.contextmanager
def _protocol_state(state, preset: Optional[str]):
    """The store a protocol runs in: --home as given, else a temporary one."""
    from breakfast_cli.memory import episodic
    from breakfast_cli.resources import preset_path

    if state.home_option is None:
        with tempfile.TemporaryDirectory(prefix="breakfast-") as tmp:
            run_state = state.with_home(Path(tmp))
            episodic.teach(run_state.store, run_state.catalog, episodic.load_preset(preset_path(preset or "paper-7"), run_state.catalog))
            yield run_state
        return
    if preset is not None:
        path = preset_path(preset)
        known = {b.items: b.name for b in state.memory()}
        new = [b for b in episodic.load_preset(path, state.catalog) if known.get(b.items) != b.name]
        if new:
            episodic.teach(state.store, state.catalog, new)
    yield state


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "serve")
    def serve(
        ctx: typer.Context,
        name: Optional[str] = typer.Argument(None, help="Breakfast to serve; none: the least eaten of the last k days."),
        seed: Optional[int] = typer.Option(None, "--seed", help="Seed for breaking ties between least-eaten options."),
        stm_days: Optional[int] = typer.Option(None, "--stm-days", help="STM window k in days (stored for later runs)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Serve a breakfast: print the robot's task plan and log the day in STM."""
        from breakfast_cli.memory import stm
        from breakfast_cli.serving import serve_once

        state = get_state(ctx)
        served = serve_once(state, name, seed, stm_days)
        if json_out:
            emit_json(served.to_json())
        else:
            _print_served(served, stm_days or stm.load(state.store).k)

    @command(app, "simulate-days")
    def simulate_days(
        ctx: typer.Context,
        days: int = typer.Option(15, "--days", help="Number of days (breakfasts) to run."),
        stm_every: int = typer.Option(5, "--stm-every", help="Every N-th day no name is given and STM chooses."),
        stm_days: int = typer.Option(5, "--stm-days", help="STM window k in days."),
        preset: Optional[str] = typer.Option(
            None, "--preset", help="Breakfasts to teach first (default paper-7; with --home, the memory as it is)."
        ),
        seed: int = typer.Option(0, "--seed", help="Seed for requested days and STM ties."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Experiment 1's multi-day protocol (symbolic): requested days and STM days."""
        from breakfast_cli.experiments.days import check_protocol, run_days, summary
        from breakfast_cli.memory import stm

        stm.check_k(stm_days)
        check_protocol(days, stm_every)
        state = get_state(ctx)
        with _protocol_state(state, preset) as run_state:
            served = run_days(run_state, days, stm_every, stm_days, seed)
            names = [b.name for b in run_state.memory()]
        table_rows = summary(served, names)
        if json_out:
            emit_json(
                {
                    "days": [{"day": s.day, "breakfast": s.breakfast, "reason": s.reason} for s in served],
                    "summary": table_rows,
                }
            )
            return
        _print_protocol(served, table_rows, days, stm_every, stm_days, seed)


def _print_protocol(served, rows, days, stm_every, k, seed) -> None:
    from rich.table import Table

    out = console()
    log = Table(title=f"{days} days, STM every {stm_every}th day, k = {k}, seed {seed}")
    for col in ("day", "breakfast", "chosen by", "eaten in last k days (before)"):
        log.add_column(col)
    for s in served:
        if s.reason == "least-eaten":
            low = min(s.counts.values())
            note = f"{s.counts[s.breakfast]} (min {low})"
            log.add_row(str(s.day), s.breakfast, "[cyan]STM[/cyan]", note)
        else:
            log.add_row(str(s.day), s.breakfast, "user", "")
    out.print(log)
    table = Table(title="Experiment 1 (symbolic): how often each breakfast was chosen")
    table.add_column("breakfast", style="bold")
    table.add_column("times chosen", justify="right")
    table.add_column("times chosen by STM", justify="right")
    for name, row in rows.items():
        table.add_row(name, str(row["chosen"]), str(row["by_stm"]))
    out.print(table)
