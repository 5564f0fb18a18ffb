"""serve and simulate-days."""

from __future__ import annotations

import contextlib
import tempfile
from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.command_line.support import (
    DRY_RUN_OPTION,
    HOUSEHOLD_OPTION,
    MAX_SIM_SEEDS,
    ROS_OPTION,
    YES_OPTION,
    check_ros_flags,
    RECOVERY_OPTION,
    ROBOT_OPTION,
    ROBOT_SEED_OPTION,
    command,
    console,
    emit_json,
    get_state,
    parse_seed_range,
    sim_output_flag,
    sim_status,
)
from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.text import every, plural, yes_no
from breakfast_cli.command_line.completion import breakfast_names
from breakfast_cli.command_line.sim_reports import print_shard_written, sim_protocol_doc
from breakfast_cli.command_line.lerobot_option import LEROBOT_HELP, lerobot_append, lerobot_line, lerobot_run
from breakfast_cli.sessions.app_state import AppState, apply_sim_options

VIDEO_HELP = ("With --sim: film the setup into this .gif or .mp4 (a room camera at 320x240 every 0.5 simulated s, "
              "the head view inset, the current step; .mp4 needs breakfast-cli[video]).")
VIDEO_DIR_HELP = "With --sim: film every setup into this directory, one GIF per seed and day."
RECORD_HELP = ("With --sim: record the run into this .mcap file for Foxglove (camera, depth, laser, odometry, "
               "the robot's beliefs, the truth under /truth/; needs breakfast-cli[record]).")
RECORD_DIR_HELP = "With --sim: record every setup into this directory, one .mcap per seed and day."

REASON_TEXT = {
    "requested": "as requested",
    "least-eaten": "least eaten in the last {k} days",
    "surprise": "a new breakfast, never taught",
}


def print_served(served, k: int) -> None:
    """The day's choice and the task plan, and with --sim the per-object outcomes."""
    from rich.table import Table

    out = console()
    why = REASON_TEXT[served.reason].format(k=k)
    out.print(f"[bold]day {served.day}[/bold]: serving [bold]{served.breakfast}[/bold] ({why}): {', '.join(served.items)}")
    if served.outcome is None:
        table = Table(title="task plan")
        table.add_column("#", justify="right")
        table.add_column("step")
        for i, step in enumerate(served.plan, 1):
            table.add_row(str(i), step.describe())
        out.print(table)
        return
    print_outcome(served.outcome)


def print_outcome(outcome: dict) -> None:
    from rich.table import Table

    out = console()
    believed = outcome.get("scored_by") == "robot"  # over --ros: no ground truth on the mind's side
    table = Table(title="what the robot believes it did (the robot's driver scores it)" if believed else
                  "what the robot did (scored against the simulator's ground truth)")
    for col in ("object", "result", "PE", "ME", "GE", "slot error", "seen off by", "tries"):
        table.add_column(col, overflow="fold")  # wrapped, never cut off with '…' in 80 columns
    mark = lambda flag: "?" if flag is None else f"[red]{yes_no(flag)}[/red]" if flag else yes_no(flag)  # noqa: E731
    for o in outcome["objects"]:
        if o["user_fetch"]:
            table.add_row(o["item"], "[dim]fetched by the user[/dim]", "", "", "", "", "", "")
            continue
        cm = lambda v: "" if v is None else f"{100 * v:.1f} cm"  # noqa: E731
        result = "[green]at its slot[/green]" if o["delivered"] else "[red]not delivered[/red]"
        tries = str(o.get("attempts", 1)) + (f" ({', '.join(o['recoveries'])})" if o.get("recoveries") else "")
        table.add_row(o["item"], result, mark(o["pe"]), mark(o["me"]), mark(o["ge"]), cm(o.get("pose_error_m")),
                      cm(o.get("perceived_error_m")), tries)
    out.print(table)
    own = [o for o in outcome["objects"] if not o["user_fetch"] and "believed_delivered" in o]
    if own and not believed:
        thinks = [o["item"] for o in own if o["believed_delivered"]]
        silent = [o["item"] for o in own if o.get("silent")]
        out.print(f"its own report: it believes it laid {len(thinks)} of {len(own)}"
                  + (f" ({', '.join(thinks)})" if thinks and len(thinks) < len(own) else "")
                  + (f"; [red]wrongly for {', '.join(silent)}[/red]" if silent else ""))
    r = outcome.get("robot")
    if r and "localisation_error_m" in r:
        loc = r["localisation_error_m"]
        out.print(f"{r['kind']} robot in the {r['household']} household: it believed itself "
                  f"{100 * loc['mean']:.1f} cm off on average (at most {100 * loc['max']:.1f} cm) at its looks and "
                  f"places; its camera {1000 * r['camera_error_m']:.0f} mm off"
                  + (f" ({1000 * r['camera_mount_error_m']:.1f} mm on its mount, "
                     f"{'calibrated' if r.get('calibrated') else 'uncalibrated'})" if "camera_mount_error_m" in r else "")
                  + ("" if r.get("recovery", True) else "; recovery off"))
    verdict = "[green]correct[/green]" if outcome["correct"] else "[red]incorrect[/red]"
    out.print(
        f"breakfast {verdict}: {outcome['sim_seconds']:.0f} simulated s, {outcome['wall_seconds']:.1f} wall s"
        + (f", {cpu:.1f} CPU s" if (cpu := outcome.get("timing", {}).get("cpu_seconds")) is not None else "")
    )
    film = outcome.get("video")
    if film:
        out.print(f"video: {film['path']} ({film['frames']} frames, {film['bytes'] / 1e6:.1f} MB)")
    rec = outcome.get("record")
    if rec:
        out.print(f"recording: {rec['path']} ({rec['messages']} messages on {rec['topics']} topics, "
                  f"{rec['bytes'] / 1e6:.1f} MB; `breakfast record info` lists them)")


STORE_FILES = ("memory.yaml", "stm.json", "household.json", "catalog.yaml", "scene.yaml")


def check_protocol_store(state, preset: Optional[str], in_place: bool, sim: bool) -> str:
    """How a protocol treats the store --home or $BREAKFAST_HOME names (README, "simulate-days and
    your store"): 'temporary' (neither: a fresh store taught the preset), 'copy' (a copy of the
    store, which the run may change; the store is untouched; a store that holds no breakfasts is
    taught the preset in its copy) or 'in-place' (--in-place: the days are appended to its STM
    log).  --preset on a store that holds breakfasts would mix two memories: refused."""
    if preset is not None:
        from breakfast_cli.house.resources import preset_path

        preset_path(preset)  # an unknown preset is that, before whether it would mix
    if state.home_given is None:
        if in_place:
            raise BreakfastError("--in-place needs --home or $BREAKFAST_HOME (without either the protocol runs in "
                                 "a temporary store)")
        return "temporary"
    if in_place and sim:
        raise BreakfastError("--in-place is for the symbolic protocol: with --sim every seed runs in its own "
                             "temporary copy and --home is never written")
    if preset is not None and state.memory():
        raise BreakfastError(f"{state.home} ({state.home_given}) already holds {plural(len(state.memory()), 'breakfast')}; "
                             "--preset would mix them with the preset's: leave --preset out to run on the store's "
                             "memory, or give another --home")
    return "in-place" if in_place else "copy"


@contextlib.contextmanager
def _protocol_state(state, preset: Optional[str], mode: str):
    """The store a protocol runs in (see check_protocol_store)."""
    import shutil

    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.memory import episodic

    if mode == "in-place":
        if preset is not None:
            episodic.teach(state.store, state.catalog, episodic.load_preset(preset_path(preset), state.catalog))
        yield state
        return
    with tempfile.TemporaryDirectory(prefix="breakfast-") as tmp:
        if mode == "temporary":
            run_state = state.with_home(Path(tmp))
            preset = preset or "paper-7"
        else:  # a copy of the store, household and all, taken under its lock
            if preset is None and not state.memory():  # validated, household resolved, before the copy
                preset = "paper-7"  # nothing taught yet: the protocol's own breakfasts, in the copy only
            with state.store.locked():
                for name in STORE_FILES:
                    if state.store.path(name).is_file():
                        shutil.copyfile(state.store.path(name), Path(tmp) / name)
            run_state = AppState(Path(tmp), state.catalog_path, state.scene_path, state.household_option, durable=False)
        if preset is not None:
            episodic.teach(run_state.store, run_state.catalog, episodic.load_preset(preset_path(preset), run_state.catalog))
        yield run_state


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(app, "serve", outputs={"captures": "dir", "video": "video", "record": "record", "lerobot": "lerobot"})
    def serve(
        ctx: typer.Context,
        name: Optional[str] = typer.Argument(None, help="Breakfast to serve; none: the least eaten of the last k days.",
                                             autocompletion=breakfast_names),
        seed: Optional[int] = typer.Option(None, "--seed", help="Seed for breaking ties between least-eaten options."),
        stm_days: Optional[int] = typer.Option(None, "--stm-days", help="STM window k in days (stored for later runs)."),
        sim: bool = typer.Option(False, "--sim", help="Have the simulated robot lay the table in the PyBullet household."),
        captures: Optional[Path] = typer.Option(None, "--captures", help="With --sim: save the camera views and the final table here."),
        video: Optional[Path] = typer.Option(None, "--video", help=VIDEO_HELP),
        record: Optional[Path] = typer.Option(None, "--record", help=RECORD_HELP),
        lerobot: Optional[Path] = typer.Option(None, "--lerobot", help=LEROBOT_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
        ros: bool = ROS_OPTION,
        dry_run: bool = DRY_RUN_OPTION,
        yes: bool = YES_OPTION,
        site: Optional[Path] = typer.Option(None, "--site", help="With --ros: the robot's site, a directory of its "
                                            "map (map.yaml and its PGM, map_server's format) and tables.yaml, the "
                                            "tables marked on it (default: the store's, else the household's)."),
    ) -> None:
        """Serve a breakfast: print the task plan (or, with --sim, execute it; with --ros, on a robot over ROS)
        and log the day in STM."""
        from breakfast_cli.memory import stm
        from breakfast_cli.planning.serving import serve_once

        state = get_state(ctx)
        check_ros_flags(ros, sim, dry_run, yes, robot, captures, video, record)
        apply_sim_options(state, robot, household, recovery, robot_seed, sim=sim)
        flag = sim_output_flag(captures, video, record) or ("--lerobot" if lerobot is not None else None)
        if not sim and flag:
            raise BreakfastError(f"{flag} needs --sim")
        if site is not None and not ros:
            raise BreakfastError("--site needs --ros (a --sim run's robot works from its household's site)")
        summary = None
        if ros:
            from breakfast_cli.sessions.ros_mind import ros_executor, serve_dry

            execute = ros_executor(state, seed or 0, dry_run=dry_run, yes=yes, json_out=json_out, site_dir=site)
            served, dry = serve_dry(lambda: serve_once(state, name, seed, stm_days, execute=execute,
                                                       house=execute.house))
            if dry is not None:
                emit_json(dry) if json_out else None
                return
        else:
            with lerobot_run(lerobot) as stage, sim_status("serve --sim", quiet=json_out or not sim) as status:
                execute = None
                if sim:
                    from breakfast_cli.experiments.sim_days import sim_executor

                    status.update("loading the detector")
                    execute = sim_executor(state, seed or 0, captures, video=video, record=record,
                                           observers=status.observers, lerobot=stage)
                    status.update("building the household")
                served = serve_once(state, name, seed, stm_days, execute=execute)
                summary = lerobot_append(lerobot, execute.staged if execute is not None else [])
        if json_out:
            emit_json({**served.to_json(), **({"lerobot": summary} if summary is not None else {})})
        else:
            print_served(served, stm_days or stm.load(state.store).k)
            if summary is not None:
                console().print(lerobot_line(summary), markup=False, highlight=False)

    @command(app, "simulate-days", outputs={"captures": "dir", "video": "video-dir", "record": "record-dir",
                                            "lerobot": "lerobot"})
    def simulate_days(
        ctx: typer.Context,
        days: int = typer.Option(15, "--days", help="Number of days (breakfasts) to run."),
        stm_every: int = typer.Option(5, "--stm-every", help="Every N-th day no name is given and STM chooses."),
        stm_days: int = typer.Option(5, "--stm-days", help="STM window k in days."),
        preset: Optional[str] = typer.Option(
            None, "--preset", help="Breakfasts to teach first (default paper-7). With --home: the store's memory "
            "instead; --preset only on an empty --home."
        ),
        in_place: bool = typer.Option(
            False, "--in-place", help="With --home: append the days to its STM log (default: run on a copy; "
            "the store is left as it was)."
        ),
        seed: int = typer.Option(0, "--seed", help="Seed for requested days and STM ties."),
        sim: bool = typer.Option(False, "--sim", help="Have the simulated robot lay every table in the PyBullet household."),
        seeds: Optional[str] = typer.Option(None, "--seeds", help="With --sim: seeds to run, A..B (default: --seed)."),
        workers: Optional[int] = typer.Option(
            None, "--workers", help="With --sim: setups run in this many local processes (with --scheduler local: Dask workers)."),
        scheduler: Optional[str] = typer.Option(
            None, "--scheduler", help="With --sim: run the setups on Dask: 'local' (a LocalCluster) or tcp://HOST:PORT."),
        shard: Optional[str] = typer.Option(None, "--shard", help="With --sim: run part K/N of the setups; write them to --out."),
        out: Optional[Path] = typer.Option(None, "--out", help="With --shard: the shard's JSON file (merge with `reproduce merge`)."),
        captures: Optional[Path] = typer.Option(None, "--captures", help="With --sim: save camera views and final tables here."),
        video: Optional[Path] = typer.Option(None, "--video", help=VIDEO_DIR_HELP),
        record: Optional[Path] = typer.Option(None, "--record", help=RECORD_DIR_HELP),
        lerobot: Optional[Path] = typer.Option(None, "--lerobot", help=LEROBOT_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """Experiment 1's multi-day protocol: requested days and STM days (symbolic, or --sim for real)."""
        from breakfast_cli.experiments.days import check_protocol, run_days, summary
        from breakfast_cli.memory import stm

        stm.check_k(stm_days)
        check_protocol(days, stm_every)
        state = get_state(ctx)
        if state.home_given is None:  # a temporary store: the options' household, not the platform store's
            state = state.detached()
        apply_sim_options(state, robot, household, recovery, robot_seed, sim=sim)
        mode = check_protocol_store(state, preset, in_place, sim)
        if sim:
            from breakfast_cli.orchestration.execute import engine_options

            opts = engine_options(scheduler, workers, shard, out, out_only_for_shards=True)
            if lerobot is not None and shard is not None:
                raise BreakfastError("--lerobot goes without --shard: the episodes are appended by the run that "
                                     "ran them all (run the shards without it)")
            _simulate_days_sim(state, days, stm_every, stm_days, preset, parse_seed_range(seeds or str(seed), cap=MAX_SIM_SEEDS),
                               opts, captures, json_out, video, record, lerobot)
            return
        if any(v is not None for v in (seeds, workers, captures, scheduler, shard, out, video, record, lerobot)):
            raise BreakfastError("--seeds, --workers, --captures, --video, --record, --lerobot, --scheduler, --shard "
                                 "and --out need --sim")
        with _protocol_state(state, preset, mode) as run_state:
            served = run_days(run_state, days, stm_every, stm_days, seed)
            names = [b.name for b in run_state.memory()]
        table_rows = summary([x.to_json() for x in served], names)
        if json_out:
            emit_json(
                {
                    "days": [{"day": s.day, "breakfast": s.breakfast, "reason": s.reason} for s in served],
                    "summary": table_rows,
                    "store": {"mode": mode, "home": None if mode == "temporary" else str(state.home)},
                }
            )
            return
        _print_protocol(served, table_rows, days, stm_every, stm_days, seed)
        if mode == "copy":
            console().print(f"ran on a copy of {state.home}: the store is unchanged (--in-place appends the days to "
                            "it)", markup=False, highlight=False)  # wrapped to the terminal, as the tables are


def _print_protocol(served, rows, days, stm_every, k, seed) -> None:
    from rich.table import Table

    out = console()
    log = Table(title=f"{plural(days, 'day')}, STM {every(stm_every)}, k = {k}, seed {seed}")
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


def _simulate_days_sim(state, days, stm_every, k, preset, seeds, opts, captures, json_out, video=None,
                       record=None, lerobot=None) -> None:
    from breakfast_cli.experiments.robot_runs import build_plan, lerobot_stages, run_config
    from breakfast_cli.orchestration.execute import execute, shard_summary

    config = run_config("simulate-days", state, seeds, days, stm_every, k, preset, use_home_memory=True,
                        setup_options=dict(state.setup_options))
    dirs = [d for d in (video, record) if d is not None]  # checked already

    def make_dirs():
        for d in dirs:
            d.mkdir(parents=True, exist_ok=True)

    with lerobot_run(lerobot) as stage:
        plan, results = execute(lambda: build_plan(config, state, captures="all" if captures else None, videos=video,
                                                   records=record, lerobot=stage),
                                opts, json_out, captures_root=captures, before_run=make_dirs if dirs else None)
        # every task finished (run_tasks raised otherwise): the episodes in plan order, on any worker count
        summary = lerobot_append(lerobot, lerobot_stages(plan)) if results is not None else None
    if results is None:
        print_shard_written(shard_summary(plan, opts), json_out)
        return
    from breakfast_cli.command_line.commands.reproduce_cmds import emit_robot_doc

    doc = sim_protocol_doc(plan, results, state)
    if summary is not None:
        doc["lerobot"] = summary
    emit_robot_doc(config, doc, json_out)
    if summary is not None and not json_out:
        console().print(lerobot_line(summary), markup=False, highlight=False)



