"""reproduce stm-sweep: the STM window k against simulated users (the paper's future work)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import command, console, emit_json, get_state, parse_seed_range

DEFAULT_USERS = "habitual,variety,uniform,drifting"
COLUMNS = (
    ("variety_entropy", "entropy (bits)", "{:.3f}"),
    ("distinct_per_30_days", "distinct / 30 days", "{:.2f}"),
    ("repeat_gap_days", "repeat gap (days)", "{:.2f}"),
    ("satisfied", "satisfied", "{:.3f}"),
    ("ties", "ties", "{:.3f}"),
)


def _user_table(user: str, rows: list[dict], recommended: int):
    from rich.table import Table

    from breakfast_cli.experiments.users import MODELS

    table = Table(title=f"{user}: {MODELS[user].summary}")
    table.add_column("k", justify="right")
    for _, head, _ in COLUMNS:
        table.add_column(head, justify="right")
    for r in rows:
        mark = " <-" if r["k"] == recommended else ""
        table.add_row(f"{r['k']}{mark}", *["-" if r[key] is None else fmt.format(r[key]) for key, _, fmt in COLUMNS])
    return table


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(reproduce_app, "stm-sweep", outputs={"plot": "file"})
    def stm_sweep(
        ctx: typer.Context,
        k: str = typer.Option("1..14", "--k", help="STM windows to sweep: A..B, N or A,B,C (days, each >= 1)."),
        users: str = typer.Option(DEFAULT_USERS, "--users", help="Simulated user models, comma-separated."),
        days: int = typer.Option(90, "--days", help="Days each simulated user lives with the robot."),
        seeds: str = typer.Option("0..29", "--seeds", help="Seeds A..B: one simulated person per seed and model."),
        robot_share: float = typer.Option(0.2, "--robot-share", help="Share of robot-chosen days (0.2: every 5th, the paper's)."),
        preset: str = typer.Option("paper-7", "--preset", help="The taught memory the users choose from (preset or YAML file)."),
        plot: Optional[Path] = typer.Option(None, "--plot", help="Also draw the sweep into this PNG file."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Beyond the paper: the STM window k against simulated users (variety, repeats, satisfaction, ties)."""
        from breakfast_cli.experiments import stm_sweep as sw
        from breakfast_cli.experiments.users import check_users
        from breakfast_cli.house.resources import preset_path
        from breakfast_cli.memory.episodic import load_preset

        state = get_state(ctx)
        ks = sw.parse_k_range(k)
        models = check_users(users)
        share = sw.check_share(robot_share)
        sw.check_days(days, share)
        seed_list = sw.check_seeds(parse_seed_range(seeds))
        memory = load_preset(preset_path(preset), state.catalog)
        sw.check_size(ks, seed_list, len(memory))
        start = time.perf_counter()
        result = sw.sweep(len(memory), ks, models, seed_list, days, share)
        wall = time.perf_counter() - start
        choice = sw.recommend(result)
        if plot is not None:
            title = (f"STM window k against simulated users: {preset} ({len(memory)} options), {days} days, "
                     f"robot-chosen share {robot_share:g}, {len(seed_list)} seeds")
            try:
                sw.plot(result, plot, choice["k"], title)
            except OSError as exc:
                raise BreakfastError(f"cannot write {plot}: {exc.strerror or exc}") from None
        rows = result.rows()
        if json_out:
            emit_json({"rows": rows, "recommendation": choice})
            return
        out = console()
        for u in models:
            out.print(_user_table(u, [r for r in rows if r["user"] == u], choice["k"]))
        out.print(f"[bold]recommended k = {choice['k']}[/bold]: {choice['why']}")
        out.print(f"[dim]{len(ks) * len(models) * len(seed_list)} runs of {days} days over {preset} "
                  f"({len(memory)} options) in {wall:.2f} s[/dim]")
        if plot is not None:
            out.print(f"wrote {plot}")
