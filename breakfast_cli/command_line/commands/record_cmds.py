"""record info: what a recording (serve --sim --record run.mcap) holds; record layout: a Foxglove layout for it;
record export: recordings as LeRobot episodes."""

from __future__ import annotations

from pathlib import Path

import typer

from breakfast_cli.command_line.support import command, console, emit_json

record_app = typer.Typer(help="Recordings of simulated runs (MCAP, for Foxglove): what they hold.",
                         rich_markup_mode=None, pretty_exceptions_enable=False, no_args_is_help=True)


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(record_app, "info")
    def info(
        path: Path = typer.Argument(..., help="A recording (.mcap) written with --record."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """The topics, their message counts and schemas, the duration, and the setup's outcome."""
        from rich.table import Table

        from breakfast_cli.recording.reader import recording_info

        doc = recording_info(path)
        if json_out:
            emit_json(doc)
            return
        out = console()
        table = Table(title=f"{doc['path']}: {doc['messages']} messages over {doc['duration_s']:.1f} simulated s "
                            f"({doc['bytes'] / 1e6:.1f} MB)")
        for col in ("topic", "schema", "messages"):
            table.add_column(col, overflow="fold")
        for t in doc["topics"]:
            table.add_row(t["topic"], t["schema"] or "", str(t["messages"]))
        out.print(table)
        run = doc["run"]
        if run:
            out.print("run: " + ", ".join(f"{k} {v}" for k, v in sorted(run.items()) if k != "writer"))
        outcome = doc["outcome"]
        if outcome is None:
            out.print("no outcome stored (the run did not finish scoring)")
            return
        from breakfast_cli.command_line.commands.serve_cmds import print_outcome

        print_outcome(outcome)

    @command(record_app, "layout", outputs={"out": "file"})
    def layout(
        out: Path = typer.Option(..., "--out", help="The layout file to write (.json); import it in Foxglove."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """A Foxglove layout for the recordings: camera and detections, depth, the 3D scene with the
        belief beside the truth, the narration, the believed and true base position over time."""
        from breakfast_cli.recording.layout import layout_json

        from breakfast_cli.base.outputs import write_file

        write_file(out, layout_json() + "\n", "--out")  # the one writer: a device written through, a link followed
        if json_out:
            emit_json({"out": str(out)})
            return
        typer.echo(f"layout written to {out} (in Foxglove: Layouts > Import from file)")

    @command(record_app, "export", outputs={"lerobot": "lerobot"})
    def export(
        paths: list[Path] = typer.Argument(..., help="Recordings (.mcap) written with --record."),
        lerobot: Path = typer.Option(..., "--lerobot", help="The LeRobot v3.0 dataset directory to add them to "
                                     "(one episode each; needs breakfast-cli[lerobot])."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Add recordings to a LeRobot dataset, one episode each: the robot's own frames (held from look
        to look), joint readings, believed base and commands, with the outcome as labels."""
        from breakfast_cli.command_line.lerobot_option import lerobot_append, lerobot_line, lerobot_run
        from breakfast_cli.recording.lerobot_export import check_exportable, stage_recording

        for p in paths:  # every file before any is read in full: a bad one is one line, nothing written
            check_exportable(p)
        with lerobot_run(lerobot) as stage:
            staged = []
            for i, p in enumerate(paths, 1):
                stage_recording(p, stage / f"recording-{i:03d}")
                staged.append(stage / f"recording-{i:03d}")
            summary = lerobot_append(lerobot, staged)
        if json_out:
            emit_json(summary)
            return
        typer.echo(lerobot_line(summary))

    app.add_typer(record_app, name="record")
