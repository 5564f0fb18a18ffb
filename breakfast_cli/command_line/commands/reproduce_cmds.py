"""reproduce table1 | table2 | table3 | all: the paper's robot tables, ours beside theirs."""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Optional

import typer

from breakfast_cli.command_line.support import (
    HOUSEHOLD_OPTION,
    MAX_SIM_SEEDS,
    RECOVERY_OPTION,
    ROBOT_OPTION,
    ROBOT_SEED_OPTION,
    check_options,
    command,
    console,
    emit_json,
    get_state,
    parse_seed_range,
)
from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.outputs import check_output_dir, write_file
from breakfast_cli.base.text import plural, yes_no
from breakfast_cli.command_line.completion import choices, households
from breakfast_cli.sessions.app_state import ROBOTS, apply_sim_options
from breakfast_cli.command_line.sim_reports import (
    print_shard_written,
    print_sim_protocol,
    robot_labels,
    sim_protocol_doc,
    timing_lines,
)

SEEDS_HELP = "Seeds, A..B: each seed is one 15-day household history."
WORKERS_HELP = "Setups run in this many local processes (with --scheduler local: Dask workers)."
SCHEDULER_HELP = "Run the setups on Dask: 'local' (a LocalCluster on this machine) or tcp://HOST:PORT."
SHARD_HELP = "Run part K/N of the setups and write them to --out (merge the parts with `reproduce merge`)."
SHARD_OUT_HELP = "With --shard: the shard's JSON file."
VIDEOS = "videos"  # reproduce all --video: OUT[/ROBOT-HOUSEHOLD]/videos/seed-S-day-01.gif
RECORDINGS = "recordings"  # reproduce all --record: OUT[/ROBOT-HOUSEHOLD]/recordings/seed-S-day-01.mcap


def _config(command, state, seeds, days=15, teach=False, surprise_seeds=(), creativity_seeds=(), report_pictures=False):
    """The paper's tables are for Table I's seven breakfasts, whatever --home holds."""
    from breakfast_cli.experiments.robot_runs import run_config

    return run_config(command, state, seeds, days, 5, 5, "paper-7", use_home_memory=False,
                      teach_seeds=seeds if teach else (), surprise_seeds=surprise_seeds,
                      creativity_seeds=creativity_seeds, report_pictures=report_pictures,
                      setup_options=dict(state.setup_options))


def _run_table(state, config, scheduler, workers, shard, out, json_out) -> None:
    """table1/2/3: plan, run (or run one shard), print."""
    from breakfast_cli.experiments.robot_runs import build_plan
    from breakfast_cli.orchestration.execute import engine_options, execute, shard_summary

    opts = engine_options(scheduler, workers, shard, out, out_only_for_shards=True)
    plan, results = execute(lambda: build_plan(config, state), opts, json_out)
    if results is None:
        print_shard_written(shard_summary(plan, opts), json_out)
        return
    emit_robot_doc(config, robot_doc(plan, results, state), json_out)


def robot_doc(plan, results, state, out: Path | None = None, stage: Path | None = None) -> dict:
    """The JSON of the command the plan was made for (``plan.config.command``), from its tasks' results;
    the same for one run and for merged shards.  ``all`` also writes OUT/report.md (into ``stage``
    when the report is built in a staging directory that becomes OUT: reproduce merge)."""
    from breakfast_cli.experiments import paper_tables as pt
    from breakfast_cli.experiments.robot_runs import learning_errors, protocol_runs, surprise_rows

    config = plan.config
    if config.command == "simulate-days":
        return sim_protocol_doc(plan, results, state)
    runs = protocol_runs(plan, results)
    t3 = {"rows": [{"seed": seed, **row} for seed in config.surprise_seeds
                   for row in pt.table3(surprise_rows(plan, results, seed))]}
    labels = robot_labels(state, config)
    if config.command == "table3":
        return {**t3, **labels}
    accuracy, timing = pt.setup_accuracy(runs), pt.timing(runs)
    if config.command == "table2":
        return {"rows": pt.table2(runs, state.catalog), "accuracy": accuracy, "timing": timing, **labels}
    t1 = {"rows": pt.table1(runs, plan.memory, learning_errors(plan, results), len(config.teach_seeds)),
          "accuracy": accuracy, "timing": timing}
    if config.command == "table1":
        return {**t1, **labels}
    return {**_all_doc(config, state, t1, pt.table2(runs, state.catalog), t3, out, stage or out), **labels}



def _all_doc(config, state, t1, t2, t3, out: Path, stage: Path) -> dict:
    from breakfast_cli.experiments import creativity as cx
    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.memory.episodic import load_preset

    creativity = []
    for preset, n in (("paper-7", 50), ("large-20", 200), ("unconventional-12", 50)):
        mem = load_preset(preset_path(preset), state.catalog)
        creativity.append({"preset": preset, **cx.reproduce(mem, state.catalog, n, list(config.creativity_seeds))})
    report = _report(t1, t2, t3, creativity, list(config.seeds), config.days, list(config.creativity_seeds),
                     stage, stage / "captures", cx)
    write_file(stage / "report.md", report)
    return {"table1": t1, "table2": {"rows": t2}, "table3": t3, "creativity": creativity, "report": str(out / "report.md")}


def write_results(out: Path, doc: dict) -> None:
    """OUT/results.json: the command's JSON beside its report."""
    write_file(out / "results.json", json.dumps(doc, indent=2) + "\n")


def emit_robot_doc(config, doc, json_out: bool) -> None:
    if json_out:
        emit_json(doc)
        return
    if config.command == "simulate-days":
        print_sim_protocol(doc, config.days, config.stm_every, config.stm_days)
        return
    n, days = len(config.seeds), config.days
    if config.command == "table1":
        _print_table(f"Table I over {plural(n, 'seed')} x {plural(days, 'day')} (ours beside the paper's 15 runs)",
                     table1_rows(doc), doc["accuracy"], doc["timing"])
    elif config.command == "table2":
        _print_table(f"Table II over {plural(n, 'seed')} x {plural(days, 'day')}", table2_rows(doc["rows"]), doc["accuracy"], doc["timing"])
    elif config.command == "table3":
        con = console()
        con.print(_rich("Table III (ours): surprises the robot created and set up", *table3_rows(doc)))
        con.print(_rich("Table III (the paper's)", *paper_table3_rows()))
    else:
        con = console()
        t1 = doc["table1"]
        con.print(_rich("Table I (ours beside the paper's)", *table1_rows(t1)))
        con.print(_rich("Table II", *table2_rows(doc["table2"]["rows"])))
        con.print(_rich("Table III (ours)", *table3_rows(doc["table3"])))
        con.print(_rich("Table III (the paper's)", *paper_table3_rows()))
        for line in summary_lines(t1["accuracy"], t1["timing"]):
            con.print(line)
        con.print(f"report written to {doc['report']}")


def check_report_dir(out: Path) -> None:
    """A report directory that can be created and written (issue 8's output-path check)."""
    check_output_dir(out, "--out")


def make_report_dir(out: Path) -> None:
    """Create OUT and empty its captures and videos (an older run's must not end up in this report)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BreakfastError(f"cannot create {out}: {exc.strerror or exc}") from None
    shutil.rmtree(out / "captures", ignore_errors=True)
    shutil.rmtree(out / VIDEOS, ignore_errors=True)
    shutil.rmtree(out / RECORDINGS, ignore_errors=True)


def _rich(title, headers, rows):
    from rich.table import Table

    table = Table(title=title)
    for h in headers:
        table.add_column(h)
    for r in rows:
        table.add_row(*[str(c) for c in r])
    return table


def table1_rows(doc):
    headers = ["breakfast option", "accuracy", "paper", "STM", "paper", "LE", "paper"]
    rows = [[", ".join(r["items"]), r["accuracy"], r["paper"]["accuracy"], r["stm"], r["paper"]["stm"],
             r["learning_error"] or "-", r["paper"]["learning_error"]] for r in doc["rows"]]
    return headers, rows


def table2_rows(rows):
    headers = ["object", "PE", "paper", "ME", "paper", "GE", "paper"]
    return headers, [[r["object"], r["pe"], r["paper"]["pe"], r["me"], r["paper"]["me"], r["ge"], r["paper"]["ge"]] for r in rows]


def table3_rows(doc):
    headers = ["seed", "breakfast option (ours)", "valid?", "repaired?", "LE", "PE", "ME", "correct"]
    rows = [[r["seed"], ", ".join(r["items"]), yes_no(r["valid"]), yes_no(r["repaired"]),
             r["learning_error"], r["pe"], r["me"], yes_no(r["correct"])] for r in doc["rows"]]
    return headers, rows


def paper_table3_rows():
    from breakfast_cli.experiments.paper_tables import PAPER_TABLE3

    # the paper prints "Yes"; shown beside ours in our one spelling (its JSON keeps the paper's text)
    return ["paper's breakfast option", "valid?", "LE", "PE", "ME"], [[r[0], yes_no(r[1]), *r[2:]] for r in PAPER_TABLE3]


def summary_lines(accuracy, timing) -> list[str]:
    return [
        f"correct setups per seed: {', '.join(accuracy['per_seed'])} (mean {accuracy['mean_correct']:.1f}/{accuracy['days']}; paper {accuracy['paper']})",
        *timing_lines(timing),
    ]



def _print_table(title, headers_rows, accuracy, timing) -> None:
    """One of the paper's tables, ours beside theirs, then setup accuracy and time per setup."""
    out = console()
    out.print(_rich(title, *headers_rows))
    for line in summary_lines(accuracy, timing):
        out.print(line)


def _markdown(headers, rows) -> str:
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |" for r in rows]
    return "\n".join(lines)


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(reproduce_app, "table1")
    def table1(
        ctx: typer.Context,
        seeds: str = typer.Option("0..2", "--seeds", help=SEEDS_HELP),
        days: int = typer.Option(15, "--days", help="Days per seed (the paper: 15)."),
        workers: Optional[int] = typer.Option(None, "--workers", help=WORKERS_HELP),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
        shard: Optional[str] = typer.Option(None, "--shard", help=SHARD_HELP),
        out: Optional[Path] = typer.Option(None, "--out", help=SHARD_OUT_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """Table I: per breakfast, accuracy (correct/chosen), STM picks and learning error."""
        state, seeds_ = get_state(ctx), parse_seed_range(seeds, cap=MAX_SIM_SEEDS)
        apply_sim_options(state, robot, household, recovery, robot_seed)
        _run_table(state, _config("table1", state, seeds_, days, teach=True), scheduler, workers, shard, out, json_out)

    @command(reproduce_app, "table2")
    def table2(
        ctx: typer.Context,
        seeds: str = typer.Option("0..2", "--seeds", help=SEEDS_HELP),
        days: int = typer.Option(15, "--days", help="Days per seed (the paper: 15)."),
        workers: Optional[int] = typer.Option(None, "--workers", help=WORKERS_HELP),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
        shard: Optional[str] = typer.Option(None, "--shard", help=SHARD_HELP),
        out: Optional[Path] = typer.Option(None, "--out", help=SHARD_OUT_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """Table II: per graspable object, perceptual, manipulation and grasp error ratios."""
        state, seeds_ = get_state(ctx), parse_seed_range(seeds, cap=MAX_SIM_SEEDS)
        apply_sim_options(state, robot, household, recovery, robot_seed)
        _run_table(state, _config("table2", state, seeds_, days), scheduler, workers, shard, out, json_out)

    @command(reproduce_app, "table3")
    def table3(
        ctx: typer.Context,
        seeds: str = typer.Option("0..0", "--seeds", help="Seeds: each seed creates and sets up 5 surprises."),
        workers: Optional[int] = typer.Option(None, "--workers", help=WORKERS_HELP),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
        shard: Optional[str] = typer.Option(None, "--shard", help=SHARD_HELP),
        out: Optional[Path] = typer.Option(None, "--out", help=SHARD_OUT_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
    ) -> None:
        """Table III: five surprises created from Table I's breakfasts, set up by the robot."""
        state, seeds_ = get_state(ctx), parse_seed_range(seeds, cap=MAX_SIM_SEEDS)
        apply_sim_options(state, robot, household, recovery, robot_seed)
        _run_table(state, _config("table3", state, (), surprise_seeds=seeds_), scheduler, workers, shard, out, json_out)

    @command(reproduce_app, "all", outputs={"lerobot": "lerobot"})  # --out: a directory, or with --shard a file (checked below)
    def reproduce_all(
        ctx: typer.Context,
        seeds: Optional[str] = typer.Option(None, "--seeds", help=SEEDS_HELP + f" [default: {FULL['seeds']}; "
                                            f"--quick: {QUICK['seeds']}]"),
        days: Optional[int] = typer.Option(None, "--days", help=f"Days per seed (the paper: 15). [default: "
                                           f"{FULL['days']}; --quick: {QUICK['days']}]"),
        quick: bool = typer.Option(False, "--quick", help="A shorter real run (about a fifth of the time): "
                                   f"seeds {QUICK['seeds']}, {QUICK['days']} days, creativity seeds "
                                   f"{QUICK['creativity_seeds']} (options given still win)."),
        workers: Optional[int] = typer.Option(None, "--workers", help=WORKERS_HELP),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help=SCHEDULER_HELP),
        shard: Optional[str] = typer.Option(None, "--shard", help=SHARD_HELP),
        creativity_seeds: Optional[str] = typer.Option(
            None, "--creativity-seeds", help="Seeds for the simulated creativity experiments. [default: "
            f"{FULL['creativity_seeds']}; --quick: {QUICK['creativity_seeds']}]"),
        out: Optional[Path] = typer.Option(
            None, "--out", help="Directory for report.md, results.json and pictures (default: report); with --shard, the shard's JSON file."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON (the report is still written)."),
        robot: Optional[str] = typer.Option(None, "--robot", help="Only this robot (default: realistic and ideal).",
                                            autocompletion=choices(ROBOTS)),
        household: Optional[str] = typer.Option(
            None, "--household", help="Only this household (default: tidy and cluttered; with --scene, that file).",
            autocompletion=households),
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
        video: bool = typer.Option(False, "--video", help="Film the first setup of each robot and household; "
                                   "its GIF goes into report.md."),
        record: bool = typer.Option(False, "--record", help="Record the first setup of each robot and household "
                                    "as an .mcap for Foxglove (needs breakfast-cli[record]); report.md links it."),
        lerobot: Optional[Path] = typer.Option(None, "--lerobot", help="Add every setup and surprise the robot "
                                               "sets up to this LeRobot v3.0 dataset (needs breakfast-cli[lerobot])."),
    ) -> None:
        """Every table of the paper, ours beside theirs, for each robot and household, into OUT/report.md."""
        from breakfast_cli.experiments.robot_runs import build_plan, video_name
        from breakfast_cli.orchestration.execute import engine_options, execute, shard_summary
        from breakfast_cli.recording.files import record_name

        preset = QUICK if quick else FULL
        seeds, days = seeds or preset["seeds"], days if days is not None else preset["days"]
        creativity_seeds = creativity_seeds or preset["creativity_seeds"]
        check_options({"days": days}, {})  # a --days left out took its value here, after the option checks
        state, seeds_, cseeds = get_state(ctx), parse_seed_range(seeds, cap=MAX_SIM_SEEDS), parse_seed_range(creativity_seeds, "--creativity-seeds")
        opts = engine_options(scheduler, workers, shard, out)  # everything checked before --out is created
        if video and shard is not None:
            raise BreakfastError("--video goes without --shard: the report that shows the video is made by `reproduce merge`")
        if record and shard is not None:
            raise BreakfastError("--record goes without --shard: the report that links the recording is made by "
                                 "`reproduce merge`")
        if lerobot is not None and shard is not None:
            raise BreakfastError("--lerobot goes without --shard: the episodes are appended by the run that ran them all")
        if record:
            from breakfast_cli.recording.files import require_record

            require_record()
        if shard is None:
            out = out if out is not None else Path("report")
            check_report_dir(out)
        combos = robot_combinations(state, robot, household, recovery, robot_seed)
        if shard is not None and len(combos) > 1:
            raise BreakfastError("a shard is one robot in one household: give --robot and --household with --shard")
        configs = [(label, s, _config("all", s, seeds_, days, teach=True, surprise_seeds=seeds_[:1],
                                      creativity_seeds=cseeds, report_pictures=True)) for label, s in combos]
        if not json_out:
            typer.echo(expected_time_line([c for _, _, c in configs], opts, quick), err=True)
        if shard is not None:
            _, run_state, config = configs[0]
            plan, _ = execute(lambda: build_plan(config, run_state), opts, json_out)
            print_shard_written(shard_summary(plan, opts), json_out)
            return
        from breakfast_cli.command_line.lerobot_option import lerobot_append, lerobot_run
        from breakfast_cli.experiments.robot_runs import lerobot_stages

        docs = []
        for label, run_state, config in configs:
            where = out / label if len(configs) > 1 else out
            film = where / VIDEOS / video_name(seeds_[0], 1) if video else None
            rec = where / RECORDINGS / record_name(seeds_[0], 1) if record else None
            with lerobot_run(lerobot) as stage:
                plan, results = execute(lambda: build_plan(config, run_state, report_video=film, report_record=rec,
                                                           lerobot=stage), opts,
                                        json_out,
                                        captures_root=where / "captures", before_run=lambda: make_report_dir(where))
                summary = lerobot_append(lerobot, lerobot_stages(plan))  # each robot's and household's in turn
            doc = robot_doc(plan, results, run_state, where)
            if summary is not None:
                doc["lerobot"] = summary
            write_results(where, doc)
            docs.append((label, doc))
        if len(docs) == 1:
            emit_robot_doc(configs[0][2], docs[0][1], json_out)
            return
        doc = {**docs[0][1], "robots": [{"label": label, "robot": d["robot"], "household": d["household"],
                                         "recovery": d["recovery"], "table1": d["table1"], "table2": d["table2"],
                                         "table3": d["table3"], "report": d["report"]} for label, d in docs]}
        doc["report"] = str(out / "report.md")
        write_file(out / "report.md", _robots_report(docs, seeds_, days, out, cseeds))
        write_results(out, doc)
        if json_out:
            emit_json(doc)
            return
        con = console()
        for label, d in docs:
            con.print(_rich(f"Table I, {d['robot']} robot, {d['household']} household (ours beside the paper's)",
                            *table1_rows(d["table1"])))
            con.print(_rich(f"Table II, {d['robot']} robot, {d['household']} household",
                            *table2_rows(d["table2"]["rows"])))
            for line in summary_lines(d["table1"]["accuracy"], d["table1"]["timing"]):
                con.print(line)
        con.print(f"report written to {out / 'report.md'} (one report per robot and household beside it)")


# reproduce all's defaults, and --quick's: one seed, five days (day 5 is an STM day), ten creativity seeds
FULL = {"seeds": "0..2", "days": 15, "creativity_seeds": "0..99"}
QUICK = {"seeds": "0..0", "days": 5, "creativity_seeds": "0..9"}


def expected_time_line(configs, opts, quick: bool) -> str:
    """What reproduce all is about to do and how long it takes, said before it starts."""
    from breakfast_cli.experiments.robot_runs import expected_cpu_seconds, task_counts

    counts = [task_counts(c) for c in configs]
    setups, teach, surprises = (sum(c[k] for c in counts) for k in ("setup", "teach", "surprise"))
    share = 1 / opts.shard[1] if opts.shard else 1.0
    cpu_min = expected_cpu_seconds(configs) * share / 60
    if opts.scheduler not in (None, "local"):
        at_once = None  # the cluster's own workers
    else:
        at_once = max(1, min(opts.workers or 1, os.cpu_count() or 1))
    what = (f"{plural(len(configs), 'robot and household run', 'robot and household runs')}: {setups} setups, "
            f"{teach} teaching trials, {surprises} surprises"
            + (f"; shard {opts.shard[0]}/{opts.shard[1]} runs about {share:.0%} of them" if opts.shard else ""))
    when = (f"{_minutes(cpu_min)} of CPU, shared by the cluster's workers" if at_once is None else
            f"expect {_minutes(cpu_min / at_once)} on {plural(at_once, 'worker')} of an idle machine "
            f"({_minutes(cpu_min)} of CPU)")
    hint = "" if quick or opts.shard else "; --quick runs one seed for five days in a fraction of it"
    return f"reproduce all: {what}; {when}{hint}"


def _minutes(m: float) -> str:
    return f"about {m:.0f} min" if m >= 1.5 else "a minute or two" if m >= 0.75 else "under a minute"


def robot_combinations(state, robot, household, recovery, robot_seed):
    """[(label, state)] for each robot x household to run: all four unless narrowed."""

    robots = [robot] if robot is not None else ["realistic", "ideal"]
    told = household is not None or state.detached().scene_choice.explicit  # --household, --scene or $BREAKFAST_SCENE
    households = [household] if told else ["tidy", "cluttered"]
    combos = []
    for h in households:
        for r in robots:
            run_state = state.detached()  # the same options, a scene of its own
            apply_sim_options(run_state, r, h, recovery, robot_seed)
            combos.append((f"{r}-{h or run_state.household}".replace("/", "_"), run_state))
    return combos


def _robots_report(docs, seeds, days, out: Path, cseeds=()) -> str:
    """The top report: Tables I, II and III for every robot and household, each beside the paper's,
    and the creativity experiments (the same for every robot: they run on memory alone)."""
    from breakfast_cli.experiments import creativity as cx

    parts = ["# breakfast-cli: the paper's tables, ours beside theirs, for each robot and household",
             f"{len(seeds)} seeds ({seeds[0]}..{seeds[-1]}) x {days} days of Experiment 1 on Table I's seven "
             "breakfasts per robot and household. Realistic: the robot estimates its own pose (odometry and laser) "
             "and carries a camera-mount error; ideal: perfect self-knowledge. The paper ran 15 setups on a real "
             "Fetch. Every error below emerged from physics, sensing, estimation and planning; ground truth only "
             "scored them. Each robot and household has its full report (its pictures, and videos or recordings "
             "when asked for) beside this one."]
    for label, d in docs:
        parts += [f"## {d['robot'].capitalize()} robot, {d['household']} household "
                  f"([full report]({Path(d['report']).relative_to(out).as_posix()}))",
                  "### Table I", _markdown(*table1_rows(d["table1"])),
                  "\n".join(f"- {line}" for line in summary_lines(d["table1"]["accuracy"], d["table1"]["timing"])),
                  "### Table II", _markdown(*table2_rows(d["table2"]["rows"])),
                  "### Table III: surprises created and set up", _markdown(*table3_rows(d["table3"]))]
        films = _videos(Path(d["report"]).parent, out)
        if films:
            parts += ["### Video: its first setup", films]
        recs = _recordings(Path(d["report"]).parent, out)
        if recs:
            parts += ["### Recording: its first setup", recs]
    parts += ["## Table III, the paper's", _markdown(*paper_table3_rows())]
    if docs and docs[0][1].get("creativity"):
        parts += [f"## Simulated creativity experiments ({plural(len(cseeds), 'seed')})",
                  cx.markdown_table(docs[0][1]["creativity"])]
    return "\n\n".join(parts) + "\n"


def _videos(where: Path, out: Path) -> str:
    """Markdown for the GIFs filmed into WHERE/videos (reproduce all --video), linked from OUT."""
    films = sorted((where / VIDEOS).glob("*.gif"))
    return "\n".join(f"![{p.stem}: room camera, head view inset, current step]({p.relative_to(out).as_posix()})"
                     for p in films)


def _recordings(where: Path, out: Path) -> str:
    """Markdown links to the MCAP recordings in WHERE/recordings (reproduce all --record), from OUT."""
    recs = sorted((where / RECORDINGS).glob("*.mcap"))
    return "\n".join(f"- [{p.name}]({p.relative_to(out).as_posix()}): open it in Foxglove "
                     f"(`breakfast record info {p.relative_to(out).as_posix()}` lists what it holds)" for p in recs)


def _report(t1, t2, t3, creativity, seeds, days, cseeds, out: Path, caps: Path, cx) -> str:
    first = sorted(caps.glob("experiment1/seed-*/day-*/dining-final.png"))[:3]
    surprises = sorted(caps.glob("surprises/seed-*/surprise-*/dining-final.png"))
    pics = lambda paths: "\n".join(f"![{p.parent.name}]({p.relative_to(out).as_posix()})" for p in paths)  # noqa: E731
    seeds_text = f"{seeds[0]}..{seeds[-1]}"
    return "\n\n".join(
        [
            "# breakfast-cli: the paper's tables, ours beside theirs",
            f"Robot experiments in the simulated household: {plural(len(seeds), 'seed')} ({seeds_text}) x {plural(days, 'day')} of "
            "Experiment 1 on Table I's seven breakfasts; the paper ran 15 setups on a real Fetch. "
            "Every error below emerged from physics, sensing, estimation and planning; ground truth only scored them.",
            "## Table I: setting up the taught breakfasts",
            _markdown(*table1_rows(t1)),
            "\n".join(f"- {line}" for line in summary_lines(t1["accuracy"], t1["timing"])),
            "LE is measured by teaching each breakfast with `teach --sim-place` once per seed.",
            "## Table II: errors per graspable object",
            _markdown(*table2_rows(t2)),
            "## Table III: surprises created and set up",
            _markdown(*table3_rows(t3)),
            "The paper's:",
            _markdown(*paper_table3_rows()),
            f"## Simulated creativity experiments ({plural(len(cseeds), 'seed')})",
            cx.markdown_table(creativity),
            "## Pictures: the dining table after setup",
            pics(first) or "(no captures)",
            pics(surprises),
            *(["## Video: the first setup (`--video`)", _videos(out, out)] if (out / VIDEOS).is_dir() else []),
            *(["## Recording: the first setup (`--record`)", _recordings(out, out)]
              if (out / RECORDINGS).is_dir() else []),
        ]
    ) + "\n"
