"""map: the robot's own mapping run, driven round the empty simulated house by a person."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import HOUSEHOLD_OPTION, ROBOT_SEED_OPTION, command, console, emit_json, get_state
from breakfast_cli.sessions.app_state import apply_sim_options


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "map", outputs={"out": "dir"})
    def map_cmd(
        ctx: typer.Context,
        sim: bool = typer.Option(False, "--sim", help="Map the simulated household (the only robot this command drives)."),
        household: Optional[str] = HOUSEHOLD_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
        seed: int = typer.Option(0, "--seed", help="Seed for the run's wheel slip and laser noise."),
        out: Optional[Path] = typer.Option(None, "--out", help="Write map.pgm and map.yaml (map_server's format) "
                                           "here; other files in the directory (a site's tables.yaml) stay."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """A person drives the realistic robot round the empty house along a covering route; the
        robot builds an occupancy map from its own laser and odometry (scan matching, a pose
        graph with loop closures: the `mapping` extra), writes it in map_server's format and
        the simulator reports its error against the true floor plan."""
        if not sim:
            raise BreakfastError("map needs --sim (a real Fetch maps with its own slam_karto or gmapping)")
        state = get_state(ctx)
        apply_sim_options(state, "realistic", household, True, robot_seed, sim=False)
        from breakfast_cli.base.progress import progress_bar
        from breakfast_cli.house.resources import household_label
        from breakfast_cli.sessions.mapping import map_files, route_legs, run_mapping

        label = household_label(state.scene.source)
        route = route_legs(state.scene)
        with progress_bar(len(route), "mapping run", json_out) as tick:
            run = run_mapping(state.scene, state.catalog, seed=seed, robot_seed=robot_seed, route=route, tick=tick)
        doc = run.to_json()
        if out is not None:
            from breakfast_cli.base.outputs import staged_dir, write_file

            made_by = (f"breakfast map --sim --household {label} --seed {seed} --robot-seed {robot_seed} "
                       f"--out {out}")
            with staged_dir(out) as tmp:
                for name, data in map_files(run, made_by).items():
                    write_file(Path(tmp) / name, data)
            doc["out"] = str(out)
        if json_out:
            emit_json(doc)
            return
        _print(doc)


def _print(doc: dict) -> None:
    out = console()
    e, t, s = doc["error"], doc["trajectory_error"], doc["slam"]
    out.print(f"{doc['household']}: driven {doc['drive']['distance_m']:.1f} m in {doc['drive']['sim_seconds']:.0f} "
              f"simulated s, {s['scans']} scans, {s['keyframes']} keyframes, {s['matched']} matched, "
              f"{s['loop_closures']} loop closures of {s['loop_candidates']} tried")
    w = e.get("wall_offset_m", {})
    walls = ", ".join(f"{k} {v * 100:+.1f}" for k, v in w.items() if k != "mean" and v is not None)
    out.print(f"map against the true floor plan: surface distance mean {e['surface_distance_m']['mean'] * 100:.1f} cm, "
              f"max {e['surface_distance_m']['max'] * 100:.1f} cm; wall offset mean {w.get('mean', 0) * 100:+.1f} cm "
              f"({walls}); rotation {e['alignment']['rotation_deg']:+.2f} deg, shift "
              f"({e['alignment']['dx_m'] * 100:+.1f}, {e['alignment']['dy_m'] * 100:+.1f}) cm; "
              f"the laser's own range bias {e['laser_range_bias_m'] * 100:+.1f} cm")
    out.print(f"keyframe poses: mean {t['position_m']['mean'] * 100:.1f} cm, max {t['position_m']['max'] * 100:.1f} cm, "
              f"heading max {t['heading_deg']['max']:.2f} deg; CPU {doc['timing']['cpu_seconds']['drive']:.1f} s driving, "
              f"{doc['timing']['cpu_seconds']['mapping']:.1f} s mapping")
    if "out" in doc:
        out.print(f"wrote {doc['out']}/map.pgm and map.yaml")
