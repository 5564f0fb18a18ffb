"""reproduce merge: shards from --shard K/N (a CI matrix, say) back into one run's report and JSON."""

from __future__ import annotations

from pathlib import Path
from typing import List

import typer

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.command_line.support import command, get_state


def _check_household(config, state, first: str) -> None:
    """The merge re-plans the schedule: it must see the catalog, scene and breakfast-cli the shards ran with."""
    from breakfast_cli.orchestration.environment import household_digests, software_versions

    here = {**household_digests(state), "breakfast-cli": software_versions()["breakfast-cli"]}
    ran = config.environment
    for key, label in (("catalog", "catalog file"), ("scene", "scene file"), ("breakfast-cli", "breakfast-cli version")):
        if ran.get(key) != here[key]:
            hint = f" (pass the same --{key} as the shards)" if key in ("catalog", "scene") else ""
            raise BreakfastError(f"{first} was run with another {label} than this merge sees: "
                                 f"{ran.get(key)} vs {here[key]}{hint}")


def register(app: typer.Typer, reproduce_app: typer.Typer) -> None:
    @command(reproduce_app, "merge", outputs={"out": "dir"})
    def merge(
        ctx: typer.Context,
        shards: List[Path] = typer.Argument(..., help="Shard files written by --shard K/N --out FILE."),
        out: Path = typer.Option(..., "--out", help="Directory for results.json (and, for `reproduce all`, report.md and its pictures)."),
        json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    ) -> None:
        """Merge shard files into the report and JSON that one run over all their tasks gives."""
        from breakfast_cli.base.outputs import staged_dir
        from breakfast_cli.command_line.commands.reproduce_cmds import emit_robot_doc, robot_doc, write_results
        from breakfast_cli.experiments.robot_runs import RunConfig, build_plan
        from breakfast_cli.orchestration.shards import check_same_config, merged_results, read_shard, schedule_keys
        from breakfast_cli.orchestration.tasks import write_captures

        state = get_state(ctx)
        docs = [read_shard(p) for p in shards]  # each validated against the shard schema (shard_schema.py)
        config_doc = check_same_config(docs)
        try:
            config = RunConfig.from_json(config_doc)
        except TypeError as exc:
            raise BreakfastError(f"{docs[0]['path']}: a configuration this breakfast-cli does not know ({exc})") from None
        _check_household(config, state, docs[0]["path"])
        keys = schedule_keys(config_doc)
        results = merged_results(docs, keys)  # every task exactly once, before the schedule is planned
        plan = build_plan(config, state)
        if [t.key for t in plan.tasks] != keys:
            raise BreakfastError(f"{docs[0]['path']}: its configuration plans other tasks than the shards hold")
        _check_items(plan.tasks, results, docs)
        with staged_dir(out) as stage:  # built beside --out, moved into place only when complete
            for task in plan.tasks:
                write_captures(stage / "captures", task, results[task.key])
            doc = robot_doc(plan, results, state, out, stage=stage)
            write_results(stage, doc)
        emit_robot_doc(config, doc, json_out)


def _check_items(tasks, results, docs) -> None:
    """A setup's scored objects are among what it was asked to set up (each once)."""
    owner = {key: d["path"] for d in docs for key in d["tasks"]}
    for task in tasks:
        outcome = results[task.key].get("outcome")
        if outcome is None:
            continue
        items = [o["item"] for o in outcome["objects"]]
        if len(set(items)) != len(items) or not set(items) <= set(task.items):
            raise BreakfastError(f"{owner[task.key]}: results[{task.key!r}].outcome.objects: items {items[:8]} are "
                                 f"not the task's ({', '.join(task.items)})")
