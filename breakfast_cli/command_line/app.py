"""The `breakfast` command line: a thin typer layer over the library.

Each command module in breakfast_cli/command_line/commands/ registers its commands; heavy
libraries (numpy, pybullet, cv2, rich) are imported inside command bodies so
`breakfast --help` stays fast.
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Optional

import typer
from typer.core import TyperGroup

from breakfast_cli import __version__
from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.outputs import check_path_names
from breakfast_cli.command_line.support import fail
from breakfast_cli.sessions.app_state import AppState

COMMAND_MODULES = ["memory_cmds", "serve_cmds", "creativity_cmds", "perception_cmds", "reproduce_cmds", "household_cmds",
                   "stm_sweep_cmds", "feedback_cmds", "merge_cmds", "calibrate_cmds", "gui_cmds", "record_cmds", "ros_cmds",
                   "study_cmds", "site_cmds"]

_PLAIN = dict(rich_markup_mode=None, pretty_exceptions_enable=False, no_args_is_help=True)


class _Group(TyperGroup):
    """The root group: a malformed shell-completion request completes to nothing, not a traceback."""

    def _main_shell_completion(self, ctx_args, prog_name, complete_var=None):
        import os
        import sys

        from breakfast_cli.command_line.completion import bash_request_is_malformed

        var = complete_var or f"_{prog_name}_COMPLETE".replace("-", "_").upper()
        if bash_request_is_malformed(os.environ, var):
            sys.exit(0)
        return super()._main_shell_completion(ctx_args, prog_name, complete_var)


app = typer.Typer(
    help="A household robot that learns your breakfasts, lays the table and invents new ones.",
    add_completion=True,  # --install-completion / --show-completion (bash, zsh, fish, PowerShell)
    cls=_Group,
    **_PLAIN,
)
reproduce_app = typer.Typer(help="Reproduce the paper's experiments, ours printed beside theirs.", **_PLAIN)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"breakfast-cli {__version__}")
        raise typer.Exit()


@app.callback()
def root(
    ctx: typer.Context,
    home: Optional[str] = typer.Option(
        None, "--home", metavar="DIR", help="Store directory (default: $BREAKFAST_HOME, else the platform data dir)."
    ),
    catalog: Optional[str] = typer.Option(
        None, "--catalog", metavar="FILE",
        help="Object catalog YAML (default: $BREAKFAST_CATALOG, else the store's, else data/objects.yaml)."),
    scene: Optional[str] = typer.Option(
        None, "--scene", metavar="FILE",
        help="Household scene YAML (default: $BREAKFAST_SCENE, else the store's, else sim_scenes/household.yaml)."),
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Show the version."),
) -> None:
    # str, not Path: Path("") is ".", so `--home ""` would silently mean the current directory
    for flag, value in (("--home", home), ("--catalog", catalog), ("--scene", scene)):
        if value is not None and not value.strip():
            fail(f"{flag} must not be empty")
        if value is not None:
            try:
                check_path_names(Path(value), flag)  # a NUL, a name over 255 bytes: refused here, not deep inside
            except BreakfastError as exc:
                fail(str(exc))
    ctx.obj = AppState(*(None if v is None else Path(v) for v in (home, catalog, scene)))


@reproduce_app.callback()
def reproduce_root(ctx: typer.Context) -> None:
    # the paper's experiments run on its presets and the shipped household, whatever the store holds
    root_state = ctx.find_root().obj
    if isinstance(root_state, AppState):
        root_state.bound = False


for _module in COMMAND_MODULES:
    importlib.import_module(f"breakfast_cli.command_line.commands.{_module}").register(app, reproduce_app)
app.add_typer(reproduce_app, name="reproduce")
