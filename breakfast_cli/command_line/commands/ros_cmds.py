"""ros-driver: the simulated household and Fetch as a ROS 1 node (breakfast_cli.ros_driver)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import HOUSEHOLD_OPTION, ROBOT_SEED_OPTION, command, emit_json, get_state
from breakfast_cli.sessions.app_state import check_robot_seed

MAX_RATE = 20.0


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "ros-driver")
    def ros_driver(
        ctx: typer.Context,
        household: Optional[str] = HOUSEHOLD_OPTION,
        scene: Optional[Path] = typer.Option(None, "--scene", metavar="FILE", help="Your own household scene YAML."),
        seed: int = typer.Option(0, "--seed", help="Seed of the household's objects, the sensors' noise and where the "
                                 "person parked the robot."),
        robot_seed: int = ROBOT_SEED_OPTION,
        rate: float = typer.Option(1.0, "--rate", help="Simulated seconds per wall second to aim at (1: real time, as "
                                   "a real Fetch; slower when the CPU cannot keep up)."),
        json_out: bool = typer.Option(False, "--json", help="Print the outcome as JSON when stopped."),
    ) -> None:
        """Run the simulated household and Fetch as a ROS 1 node at $ROS_MASTER_URI, until Ctrl-C or SIGTERM;
        then score what the robot did against the world's truth and print it."""
        from breakfast_cli.ros_msgs import require_ros

        check_robot_seed(robot_seed)
        if not 0.05 <= rate <= MAX_RATE:
            raise BreakfastError(f"--rate must be from 0.05 to {MAX_RATE:g} (got {rate:g})")
        state = get_state(ctx)
        if scene is not None and household is not None:
            raise BreakfastError("--scene and --household exclude each other")
        if scene is not None:
            state.scene_path = scene  # read and checked below, before any ROS
            state._cache.pop("scene", None)
        if household is not None:
            from breakfast_cli.house.household import resolve_scene_path

            resolve_scene_path(None, None, None, household)
            state.household_option = household
            state._cache.pop("scene", None)
        # every argument, the scene file's contents included (empty, not YAML, an alias bomb, 5,000
        # tables, NaN; a directory or a FIFO), checked before the ROS master is reached for
        scene_obj, catalog = state.scene, state.catalog
        require_ros()
        from breakfast_cli.sessions.ros_mind import check_master

        check_master()
        from breakfast_cli.ros_driver.node import run_driver

        outcome = run_driver(scene_obj, catalog, seed=seed, robot_seed=robot_seed, rate=rate,
                             ready=lambda: typer.echo("ros-driver: the simulated Fetch is up", err=True))
        if json_out:
            emit_json(outcome)
            return
        print_driver_outcome(outcome)


def print_driver_outcome(outcome: dict) -> None:
    from breakfast_cli.command_line.commands.serve_cmds import print_outcome

    if outcome["scored"]:
        print_outcome(outcome)
    else:
        typer.echo("no report came from the robot's mind: nothing to score")
    typer.echo(f"simulated {outcome['sim_seconds']:.0f} s in {outcome['wall_seconds']:.0f} wall s "
               f"({outcome['real_time_factor']:.2f} x real time), {outcome['cpu_seconds']:.1f} CPU s")
    typer.echo("published: " + ", ".join(f"{t} {hz:g} Hz" for t, hz in outcome["rates_hz"].items()))
