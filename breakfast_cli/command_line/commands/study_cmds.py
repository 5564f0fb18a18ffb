"""study report: a study's logs (breakfast gui --participant ...) as a CSV, summaries, plots and report.md."""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer

from breakfast_cli.command_line.support import command, console, emit_json

study_app = typer.Typer(help="Studies run with `breakfast gui --participant ID`: their logs, combined.",
                        rich_markup_mode=None, pretty_exceptions_enable=False, no_args_is_help=True)


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(study_app, "report", outputs={"out": "dir"})
    def report(
        logs: List[Path] = typer.Argument(..., help="Study logs: each participant store's gui_log.jsonl."),
        out: Path = typer.Option(..., "--out", help="Directory for actions.csv, participants.csv, the plots "
                                 "and report.md (made if missing; files of the same names replaced)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """One row per action, one summary per participant (setups, accuracy, PE/ME/GE, surprises
        accepted and rejected, times), PNG plots and a report.md linking them."""
        from breakfast_cli.gui.study_report import read_logs, require_matplotlib, write_report

        require_matplotlib()
        lines = read_logs(list(logs))  # every line checked before anything is written
        doc = write_report(lines, out, list(logs))
        if json_out:
            emit_json(doc)
            return
        from rich.table import Table

        table = Table(title=f"{len(doc['participants'])} participant(s), {doc['actions']} action(s)")
        cols = ("participant", "sessions", "setups", "accuracy", "pe", "me", "ge", "accepted", "rejected")
        for c in cols:
            table.add_column(c)
        for p in doc["participants"]:
            table.add_row(*(str(p[c]) for c in cols))
        con = console()
        con.print(table)
        con.print(f"report: {Path(out) / 'report.md'}")

    app.add_typer(study_app, name="study")
