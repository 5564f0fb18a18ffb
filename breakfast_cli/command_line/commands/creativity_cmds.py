"""surprise, graph, reproduce creativity | creativity-sweep | creativity-loo."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer

from breakfast_cli.command_line.support import (
    DRY_RUN_OPTION,
    HOUSEHOLD_OPTION,
    RECOVERY_OPTION,
    ROBOT_OPTION,
    ROBOT_SEED_OPTION,
    ROS_OPTION,
    YES_OPTION,
    callback,
    check_ros_flags,
    command,
    console,
    emit_json,
    get_state,
    parse_seed_range,
    sim_output_flag,
    sim_status,
)
from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.progress import progress_bar
from breakfast_cli.command_line.completion import choices
from breakfast_cli.command_line.lerobot_option import LEROBOT_HELP, lerobot_append, lerobot_line, lerobot_run
from breakfast_cli.sessions.app_state import apply_sim_options

FORMATS = ("text", "json", "dot", "png")
JITTER_HELP = "Added to the covariance diagonal (default: chosen by leave-one-out recall; see docs/creativity.md)."
RULES_HELP = "Learn the is_required rules from the breakfasts the user taught (default, as the paper) or from all, accepted surprises too."
# `surprise` runs on its own and is the group of `surprise accept | reject` (command_line/commands/feedback_cmds.py)
surprise_app = typer.Typer(rich_markup_mode=None, pretty_exceptions_enable=False)


def _default_jitter():
    from breakfast_cli.creativity.sampler import DEFAULT_JITTER

    return DEFAULT_JITTER


def _experiment_inputs(ctx, preset, seeds, samples, jitter):
    """Validated inputs shared by the creativity experiments: state, seeds, jitter, preset memories."""
    from breakfast_cli.creativity.sampler import check_jitter
    from breakfast_cli.experiments.creativity import check_samples, load_presets

    state = get_state(ctx)
    seed_list = parse_seed_range(seeds)
    check_samples(samples)
    j = check_jitter(_default_jitter() if jitter is None else jitter)
    return state, seed_list, j, load_presets(preset, state.catalog)


def _write(path: Path, text: str) -> None:
    from breakfast_cli.base.outputs import write_file

    write_file(path, text)  # atomic; /dev/null written through; ENOSPC one line, no partial file


def _check_out_dir(path: Path) -> None:
    if not path.parent.exists() or not path.parent.is_dir():
        raise BreakfastError(f"cannot write {path}: directory {path.parent} does not exist")
    if path.is_dir():
        raise BreakfastError(f"cannot write {path}: it is a directory")


def _print_surprise(out, i: int, s, explain: bool, seed) -> None:
    head = f"surprise {i}: " if i else "surprise: "
    out.print(f"[bold]{head}{', '.join(s.items)}[/bold]")
    if not explain:
        return
    out.print(f"  sampled pseudo-LV (thresholded at 0.5): {', '.join(s.sampled) or '(empty)'}")
    rej = {k: v for k, v in s.rejected.items() if v}
    why = ", ".join(f"{v} {k.replace('_', ' ')}" for k, v in rej.items())
    out.print(f"  attempts: {s.attempts}" + (f" (dropped: {why})" if why else ""))
    if not s.added:
        out.print("  valid as sampled: every food's requirements hold")
    for a in s.added:
        out.print(f"  added [bold]{a.item}[/bold] for {a.for_}: {a.rule}")
    if seed is not None and i <= 1:
        out.print(f"  [dim](seed {seed})[/dim]")


HEADERS = {
    "same_as_memory": "same as memory",
    "invalid_repaired": "invalid, repaired",
    "duplicates": "duplicates",
    "distinct_new": "distinct new",
    "no_food": "no food *",
    "repaired_into_memory": "into memory *",
}


def _reproduce_table(results, jitter: float, seeds: list[int]):
    """One column per preset, one row per count; each cell: ours (mean ± sd over seeds) [the paper's]."""
    from rich import box
    from rich.table import Table

    from breakfast_cli.experiments.creativity import COUNTS, EXTRA, cell

    span = f"seeds {seeds[0]}..{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else f"{len(seeds)} seeds"
    table = Table(
        title=f"Creativity, simulated (paper, Experiment 2)\nours: mean ± sd over {span}, jitter {jitter:g}; \\[paper]",
        caption="* not in the paper: sets with no food are dropped; sets that repair turns into a taught "
        "breakfast are not new.  Paper figures shown only where N is the paper's.",
        box=box.SIMPLE_HEAD,
    )
    table.add_column("per run", style="bold", no_wrap=True)
    for res in results:
        table.add_column(res["preset"], justify="right", no_wrap=True)
    table.add_row("samples N", *[str(r["samples"]) for r in results], end_section=True)
    for key in COUNTS + EXTRA:
        cells = []
        for res in results:
            m, sd, theirs = cell(res, key)
            cells.append(f"{m:.1f}±{sd:.1f}" + (f" \\[{theirs}]" if theirs is not None else ""))
        table.add_row(HEADERS[key], *cells, end_section=key == COUNTS[-1])
    return table


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @callback(surprise_app, outputs={"captures": "dir", "video": "video", "record": "record", "lerobot": "lerobot"})
    def surprise_cmd(
        ctx: typer.Context,
        seed: Optional[int] = typer.Option(None, "--seed", help="Seed (same seed, same surprise); default: fresh randomness."),
        count: int = typer.Option(1, "--count", help="How many distinct new breakfasts."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        explain: bool = typer.Option(False, "--explain", help="Show the raw sample and every repair with its reason."),
        jitter: Optional[float] = typer.Option(None, "--jitter", help=JITTER_HELP),
        sim: bool = typer.Option(False, "--sim", help="Have the simulated robot set each surprise up (logged in STM)."),
        captures: Optional[Path] = typer.Option(None, "--captures", help="With --sim: save the camera views and the final table here."),
        video: Optional[Path] = typer.Option(None, "--video", help="With --sim: film the setup into this .gif or .mp4 "
                                             "(with --count N: NAME-1.gif ... NAME-N.gif beside it)."),
        record: Optional[Path] = typer.Option(None, "--record", help="With --sim: record the setup into this .mcap "
                                              "file for Foxglove (with --count N: NAME-1.mcap ... beside it)."),
        lerobot: Optional[Path] = typer.Option(None, "--lerobot", help=LEROBOT_HELP),
        rules_from: str = typer.Option("taught", "--rules-from", help=RULES_HELP),
        robot: str = ROBOT_OPTION,
        household: Optional[str] = HOUSEHOLD_OPTION,
        recovery: bool = RECOVERY_OPTION,
        robot_seed: int = ROBOT_SEED_OPTION,
        ros: bool = ROS_OPTION,
        dry_run: bool = DRY_RUN_OPTION,
        yes: bool = YES_OPTION,
    ) -> None:
        """Create a breakfast never taught: sample the Gaussian of memory, repair it by the learned rules.
        The proposal is remembered: answer it with `surprise accept` or `surprise reject`."""
        if ctx.invoked_subcommand is not None:
            if seed is not None or count != 1 or json_out or explain or jitter is not None or sim or captures or video \
                    or record or lerobot or rules_from != "taught" or robot != "realistic" or household or not recovery or robot_seed \
                    or ros or dry_run or yes:
                raise BreakfastError(f"options of `surprise` go without `{ctx.invoked_subcommand}` (put them after it if it has them)")
            return
        from breakfast_cli.creativity import surprise
        from breakfast_cli.memory import surprises as feedback

        state = get_state(ctx)
        check_ros_flags(ros, sim, dry_run, yes, robot, captures, video, record)
        apply_sim_options(state, robot, household, recovery, robot_seed, sim=sim)
        if ros and count != 1:
            raise BreakfastError("--ros sets up one surprise at a time (leave --count out)")
        ros_execute = None
        if ros:
            from breakfast_cli.sessions.ros_mind import ros_executor

            ros_execute = ros_executor(state, seed or 0, dry_run=dry_run, yes=yes, json_out=json_out)
        if count < 1:
            raise BreakfastError(f"--count must be at least 1 (got {count})")
        flag = sim_output_flag(captures, video, record) or ("--lerobot" if lerobot is not None else None)
        if not sim and flag:
            raise BreakfastError(f"{flag} needs --sim")
        feedback.check_rules_from(rules_from)
        summary = None
        store = state.store
        if not state.memory():  # checked before locking, so a failed surprise creates nothing
            raise BreakfastError("no breakfasts are taught yet: teach some first (e.g. `breakfast teach --from-file paper-7`)")
        with store.locked():  # what is read (memory, rejected sets) is what the proposal answers to
            memory = state.memory()
            found = surprise(memory, state.catalog, seed=seed, count=count, jitter=_default_jitter() if jitter is None else jitter,
                             rules_memory=feedback.rules_memory(memory, rules_from),
                             exclude=feedback.rejected_for(store, state.catalog))
            if found.note:  # fewer than asked for: the ones found, and why (exit 0)
                typer.echo(f"warning: {found.note}", err=True)
            docs = [s.to_json() for s in found]
            served = []
            if sim:
                with lerobot_run(lerobot) as stage:
                    from breakfast_cli.experiments.sim_days import sim_executor
                    from breakfast_cli.planning.serving import serve_items

                    staged = []
                    for i, s in enumerate(found, 1):
                        where = captures / f"surprise-{i}" if captures is not None and count > 1 else captures
                        film = video.with_name(f"{video.stem}-{i}{video.suffix}") if video is not None and count > 1 else video
                        rec = record.with_name(f"{record.stem}-{i}{record.suffix}") if record is not None and count > 1 else record
                        label = "surprise --sim" + (f" ({i} of {count})" if count > 1 else "")
                        with sim_status(label, quiet=json_out) as status:
                            execute = sim_executor(state, (seed or 0) + i - 1, where, video=film, record=rec,
                                                   observers=status.observers,
                                                   lerobot=None if stage is None else stage / f"surprise-{i:03d}",
                                                   kind="surprise")
                            served.append(serve_items(state, "surprise", s.items, execute=execute))
                            staged += execute.staged
                        doc = served[-1].to_json()
                        doc.pop("plan")
                        docs[i - 1] = {**doc, **docs[i - 1]}
                    summary = lerobot_append(lerobot, staged)
            if ros_execute is not None:
                from breakfast_cli.planning.serving import serve_items
                from breakfast_cli.sessions.ros_mind import serve_dry

                done, dry = serve_dry(lambda: serve_items(state, "surprise", found[0].items, execute=ros_execute,
                                                          house=ros_execute.house))
                if dry is not None:  # nothing served, nothing proposed
                    emit_json({**docs[0], **dry}) if json_out else _print_surprise(console(), 0, found[0], explain, seed)
                    return
                served.append(done)
                doc = done.to_json()
                doc.pop("plan")
                docs[0] = {**doc, **docs[0]}
            feedback.propose(store, [(s.items, served[i].day if served else None) for i, s in enumerate(found)])
        if json_out:
            # one surprise: its document gets the dataset's summary; several: a list, as before
            emit_json({**docs[0], **({"lerobot": summary} if summary else {})} if count == 1 else docs)
            return
        out = console()
        if summary is not None:
            out.print(lerobot_line(summary), markup=False, highlight=False)
        for i, s in enumerate(found, 1):
            _print_surprise(out, i if count > 1 else 0, s, explain, seed)
            if served:
                from breakfast_cli.command_line.commands.serve_cmds import print_outcome

                out.print(f"day {served[i - 1].day}: the robot sets it up")
                print_outcome(served[i - 1].outcome)  # over --ros: what the robot believes it did
        which = " --which N" if count > 1 else ""
        out.print(f"[dim]answer with `breakfast surprise accept{which} [--name NAME]` or `breakfast surprise reject{which}`[/dim]")

    app.add_typer(surprise_app, name="surprise")

    @command(app, "graph", outputs={"out": "file"})
    def graph_cmd(
        ctx: typer.Context,
        fmt: str = typer.Option("text", "--format", help="text | json | dot | png.", autocompletion=choices(FORMATS)),
        out: Optional[Path] = typer.Option(None, "--out", help="Write to this file (needed for png)."),
        json_out: bool = typer.Option(False, "--json", help="Same as --format json."),
        rules_from: str = typer.Option("taught", "--rules-from", help=RULES_HELP),
    ) -> None:
        """The is_required rules learned from the taught breakfasts (the paper's knowledge graph)."""
        from breakfast_cli.memory.surprises import check_rules_from, rules_memory

        check_rules_from(rules_from)
        if json_out:
            fmt = "json"
        if fmt not in FORMATS:
            raise BreakfastError(f"--format must be one of {', '.join(FORMATS)} (got '{fmt}')")
        if fmt == "png" and out is None:
            raise BreakfastError("--format png needs --out FILE.png")
        if out is not None:
            _check_out_dir(out)
        from breakfast_cli.creativity import graph_render
        from breakfast_cli.creativity.rules import learn_rules

        state = get_state(ctx)
        graph = learn_rules(rules_memory(state.memory(), rules_from), state.catalog)
        if fmt == "png":
            try:
                graph_render.to_png(graph, out)
            except OSError as exc:
                raise BreakfastError(f"cannot write {out}: {exc.strerror or exc}") from None
            typer.echo(f"wrote {out}")
            return
        if fmt == "json":
            import json

            text = json.dumps(graph.to_json(), indent=2) + "\n"
        elif fmt == "dot":
            text = graph_render.to_dot(graph)
        else:
            if out is None:
                if not graph.rules:
                    typer.echo(f"no rules yet: no breakfasts taught in {state.home}")
                else:
                    console().print(graph_render.to_tree(graph))
                return
            from io import StringIO

            from rich.console import Console

            buf = StringIO()
            Console(file=buf, width=100, no_color=True).print(graph_render.to_tree(graph))
            text = buf.getvalue()
        if out is None:
            sys.stdout.write(text)
        else:
            _write(out, text)
            typer.echo(f"wrote {out}")

    @command(reproduce_app, "creativity")
    def reproduce_creativity(
        ctx: typer.Context,
        preset: Optional[List[str]] = typer.Option(
            None, "--preset", help="paper-7 | large-20 | unconventional-12 | all | a YAML file (repeatable; default all)."
        ),
        samples: Optional[int] = typer.Option(None, "--samples", help="Raw samples per run (default: the paper's: 50, 200, 50)."),
        seeds: str = typer.Option("0..9", "--seeds", help="Seeds A..B (one run each)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
        jitter: Optional[float] = typer.Option(None, "--jitter", help=JITTER_HELP),
    ) -> None:
        """The paper's simulated creativity experiments: same as memory, invalid repaired, duplicates, distinct new."""
        from breakfast_cli.experiments.creativity import default_samples, reproduce

        state, seed_list, j, memories = _experiment_inputs(ctx, preset, seeds, samples, jitter)
        results = []
        with progress_bar(len(memories) * len(seed_list), "creativity runs", json_out) as tick:
            for name, mem in memories.items():
                n = samples if samples is not None else default_samples(name)
                res = reproduce(mem, state.catalog, n, seed_list, j, progress=tick)
                results.append({"preset": name, "samples": n, "jitter": j, "runs": res["runs"],
                                "reachable_new": res["reachable_new"]})
                if res["reachable_new"] == 0:  # as surprise says it (a one-breakfast memory, for one)
                    typer.echo(f"warning: {name}: no new breakfast is reachable from this memory: "
                               "distinct new is 0 in every run", err=True)
        if json_out:
            emit_json(results)
            return
        console().print(_reproduce_table(results, j, seed_list))

    @command(reproduce_app, "creativity-sweep", outputs={"plot": "file"})
    def creativity_sweep(
        ctx: typer.Context,
        preset: Optional[List[str]] = typer.Option(None, "--preset", help="Presets (repeatable, or all; default all)."),
        jitters: str = typer.Option("0,1e-4,3e-4,1e-3,3e-3,0.01,0.03,0.1,0.3", "--jitters", help="Comma-separated jitters."),
        samples: Optional[int] = typer.Option(None, "--samples", help="Raw samples per run (default: the paper's per preset)."),
        loo_samples: int = typer.Option(50, "--loo-samples", help="Samples per held-out breakfast for leave-one-out recall."),
        seeds: str = typer.Option("0..19", "--seeds", help="Seeds A..B."),
        plot: Optional[Path] = typer.Option(None, "--plot", help="Also draw the sweep into this PNG file."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Beyond the paper: same-as-memory rate, distinct new and leave-one-out recall against the jitter."""
        from rich.table import Table

        from breakfast_cli.experiments.creativity import (
            check_samples,
            choose_jitter,
            default_samples,
            jitter_sweep,
            load_presets,
            parse_jitters,
            plot_sweep,
        )

        state = get_state(ctx)
        seed_list = parse_seed_range(seeds)
        check_samples(samples)
        check_samples(loo_samples)
        js = parse_jitters(jitters)
        if plot is not None:
            _check_out_dir(plot)
        memories = load_presets(preset, state.catalog)
        sweeps = {}
        with progress_bar(len(memories) * len(js), "jitter sweep", json_out) as tick:
            for name, mem in memories.items():
                n = samples if samples is not None else default_samples(name)
                sweeps[name] = jitter_sweep(mem, state.catalog, js, n, seed_list, loo_samples, progress=tick)
        if plot is not None:
            try:
                plot_sweep(sweeps, plot)
            except OSError as exc:
                raise BreakfastError(f"cannot write {plot}: {exc.strerror or exc}") from None
        choice = choose_jitter(sweeps)
        if json_out:
            emit_json(
                {"presets": [{"preset": p, "seeds": seed_list, "rows": rows} for p, rows in sweeps.items()], "choice": choice}
            )
            return
        out = console()
        for name, rows in sweeps.items():
            n = samples if samples is not None else default_samples(name)
            t = Table(title=f"{name}: jitter sweep, {n} samples per run, LOO with {loo_samples} samples, seeds {seeds}")
            for col in ("jitter", "same-as-memory rate", "distinct new", "LOO recall (repaired)", "LOO recall (raw)"):
                t.add_column(col, justify="right")
            for r in rows:
                t.add_row(
                    f"{r['jitter']:g}",
                    f"{r['same_as_memory_rate']:.3f} ± {r['same_as_memory_rate_sd']:.3f}",
                    f"{r['distinct_new']:.1f} ± {r['distinct_new_sd']:.1f}",
                    f"{r['loo_recall']:.3f} ± {r['loo_recall_sd']:.3f}",
                    f"{r['loo_raw_recall']:.3f} ± {r['loo_raw_recall_sd']:.3f}",
                )
            out.print(t)
        t = Table(title=f"choosing the jitter: mean leave-one-out recall over {', '.join(sweeps)} (± standard error)")
        t.add_column("jitter", justify="right")
        t.add_column("LOO recall", justify="right")
        for j, m, se in zip(choice["jitters"], choice["mean_loo_recall"], choice["se"]):
            mark = " <- best" if j == choice["argmax"] else ""
            mark += " <- one-SE rule" if j == choice["one_se"] else ""
            t.add_row(f"{j:g}", f"{m:.4f} ± {se:.4f}{mark}")
        out.print(t)
        if plot is not None:
            out.print(f"wrote {plot}")

    @command(reproduce_app, "creativity-loo")
    def creativity_loo(
        ctx: typer.Context,
        preset: Optional[List[str]] = typer.Option(None, "--preset", help="Presets (repeatable, or all; default all)."),
        samples: int = typer.Option(50, "--samples", help="Samples drawn from the rest per held-out breakfast."),
        seeds: str = typer.Option("0..19", "--seeds", help="Seeds A..B."),
        jitter: Optional[float] = typer.Option(None, "--jitter", help=JITTER_HELP),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Beyond the paper: leave one taught breakfast out; how often do samples from the rest re-create it?"""
        from rich.table import Table

        from breakfast_cli.experiments.creativity import loo_recall

        state, seed_list, j, memories = _experiment_inputs(ctx, preset, seeds, samples, jitter)
        results = []
        for name, mem in memories.items():
            r = loo_recall(mem, state.catalog, samples, seed_list, j)
            results.append((name, mem, r))
        if json_out:
            emit_json(
                [
                    {
                        "preset": name,
                        "samples": samples,
                        "jitter": j,
                        "seeds": seed_list,
                        "recall": r.recall,
                        "recall_sd": r.recall_sd,
                        "raw_recall": r.raw_recall,
                        "raw_recall_sd": r.raw_recall_sd,
                        "breakfasts": [
                            {"items": list(m), "recreated": a, "raw_recreated": b}
                            for m, a, b in zip(mem, r.per_breakfast, r.raw_per_breakfast)
                        ],
                    }
                    for name, mem, r in results
                ]
            )
            return
        out = console()
        for name, mem, r in results:
            t = Table(
                title=f"{name}: leave-one-out, {samples} samples, jitter {j:g}; recall {r.recall:.3f} ± {r.recall_sd:.3f} "
                f"(raw {r.raw_recall:.3f} ± {r.raw_recall_sd:.3f})"
            )
            t.add_column("held-out breakfast")
            t.add_column("re-created (repaired)", justify="right")
            t.add_column("re-created (raw)", justify="right")
            for m, a, b in zip(mem, r.per_breakfast, r.raw_per_breakfast):
                t.add_row(", ".join(m), f"{a:.2f}", f"{b:.2f}")
            out.print(t)
        out.print("[dim]re-created: fraction of seeds in which at least one sample equals the held-out breakfast[/dim]")
