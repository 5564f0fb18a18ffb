"""calibrate: the simulated robot estimates its head camera's mount error and stores the correction."""

from __future__ import annotations

import time
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import HOUSEHOLD_OPTION, ROBOT_SEED_OPTION, command, console, emit_json, get_state
from breakfast_cli.sessions.app_state import apply_sim_options

POSES_RANGE = (3, 30)


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "calibrate")
    def calibrate_cmd(
        ctx: typer.Context,
        sim: bool = typer.Option(False, "--sim", help="Calibrate the simulated realistic robot in the PyBullet household."),
        robot_seed: int = ROBOT_SEED_OPTION,
        seed: int = typer.Option(0, "--seed", help="Seed for the household, the card poses and the sensor noise."),
        poses: int = typer.Option(8, "--poses", help=f"Card poses to hold up ({POSES_RANGE[0]}..{POSES_RANGE[1]})."),
        household: Optional[str] = HOUSEHOLD_OPTION,
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Hold the gripper's checkerboard card up to the head camera, estimate the camera's mount
        error, store the correction (calibration.yaml) for later --sim runs of this robot, and
        report the camera's error before and after (judged by the simulator, afterwards)."""
        from breakfast_cli.memory.calibration_file import check_writable, save_calibration

        if not sim:
            raise BreakfastError("calibrate needs --sim (only the simulated robot can be calibrated)")
        if isinstance(poses, bool) or not POSES_RANGE[0] <= poses <= POSES_RANGE[1]:
            raise BreakfastError(f"--poses must be from {POSES_RANGE[0]} to {POSES_RANGE[1]} (got {poses})")
        state = get_state(ctx)
        # robot seed and household checked; the old calibration is not read: this replaces it
        apply_sim_options(state, "realistic", household, True, robot_seed, sim=False)
        check_writable(state.store)
        from breakfast_cli.house.resources import household_label
        from breakfast_cli.robot.calibration import CalibrationError
        from breakfast_cli.sessions.calibration import run_calibration

        w0 = time.monotonic()
        try:
            report = run_calibration(state.scene, state.catalog, robot_seed=robot_seed, seed=seed, poses=poses,
                                     site=state.site())
        except CalibrationError as exc:
            raise BreakfastError(f"calibration failed: {exc}; nothing stored") from None
        res = report.result
        label = household_label(state.scene.source)
        procedure = {"poses": poses, "corners_found": res.corners_found, "household": label, "seed": seed}
        stored = save_calibration(state.store, robot_seed, res.correction, procedure, res.residuals)
        doc = {"robot_seed": robot_seed, "poses": poses, "corners_found": res.corners_found,
               "before": report.before, "after": report.after, "stored": str(stored),
               "seed": seed, "household": label, "correction": res.correction, "residuals": res.residuals,
               "views": [v.to_json() for v in res.views], "sim_seconds": round(report.sim_seconds, 2),
               "wall_seconds": round(time.monotonic() - w0, 2)}
        if json_out:
            emit_json(doc)
            return
        _print_report(doc)


def _print_report(doc: dict) -> None:
    from rich.table import Table

    from breakfast_cli.sessions.calibration import TEST_HEAD_POSES

    out = console()
    r = doc["residuals"]
    out.print(f"robot seed {doc['robot_seed']}: the card's corners were found in {doc['corners_found']} of "
              f"{doc['poses']} poses ({r['views_used']} used); reprojection {r['reprojection_px_before']:.2f} px "
              f"uncorrected, {r['reprojection_px_after']:.2f} px corrected")
    table = Table(title=f"head camera's error, believed against true, at {len(TEST_HEAD_POSES)} head poses "
                        "(judged by the simulator after the procedure)")
    for col in ("", "position mm (mean)", "position mm (max)", "angle deg (mean)", "angle deg (max)"):
        table.add_column(col, justify="right" if col else "left")
    for name in ("before", "after"):
        e = doc[name]
        table.add_row(name, f"{e['position_mm']:.2f}", f"{e['position_mm_max']:.2f}", f"{e['angle_deg']:.3f}",
                      f"{e['angle_deg_max']:.3f}")
    out.print(table)
    out.print(f"stored in {doc['stored']}: later --sim runs of robot seed {doc['robot_seed']} use it")
