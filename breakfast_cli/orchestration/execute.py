"""One call for the commands: run a plan's tasks on the chosen engine, or one shard of them.

    opts = engine_options(scheduler, workers, shard, out)   # all bad input caught here, before any work
    plan, results = execute(lambda: build_plan(config, state), opts, quiet)   # results None: a shard was written
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.orchestration.engines import check_engine_options, open_engine
from breakfast_cli.orchestration.runner import run_tasks
from breakfast_cli.orchestration.shards import check_out_file, parse_shard, select, write_shard
from breakfast_cli.orchestration.tasks import write_captures


@dataclass(frozen=True)
class EngineOptions:
    scheduler: str | None = None  # None: this process / the local pool; "local"; or an address
    workers: int | None = None
    shard: tuple[int, int] | None = None
    out: Path | None = None  # the shard's JSON file


def engine_options(scheduler: str | None = None, workers: int | None = None, shard: str | None = None,
                   out: Path | None = None, out_only_for_shards: bool = False) -> EngineOptions:
    """``out_only_for_shards``: the command has no --out of its own (simulate-days, table1-3)."""
    if out_only_for_shards and out is not None and shard is None:
        raise BreakfastError("--out needs --shard (the shard's JSON file); without it the JSON goes to stdout")
    address = check_engine_options(scheduler, workers, shard)
    if shard is None:
        return EngineOptions(address, workers)
    return EngineOptions(None, workers, parse_shard(shard), check_out_file(out))


def execute(make_plan, opts: EngineOptions, quiet: bool, captures_root: Path | None = None, before_run=None):
    """Reach the engine, then plan (``make_plan()``), then run the plan's tasks (or shard K/N of
    them).  Returns (plan, results), results None when a shard file was written instead.

    A cluster is reached before planning (an unreachable scheduler answers within seconds,
    however long the schedule), and ``before_run()`` is called once both are done: a run that
    cannot start has written nothing."""
    def keep(task, result) -> None:
        if captures_root is not None:
            write_captures(captures_root, task, result)
        if "captures" in result and (opts.shard is None or task.capture != "final"):
            result["captures"] = {}  # written (or not wanted): do not hold every picture in memory

    with open_engine(opts.scheduler, opts.workers) as engine:
        plan = make_plan()
        tasks = plan.tasks if opts.shard is None else select(plan.tasks, *opts.shard)
        if before_run is not None:
            before_run()
        results = run_tasks(tasks, engine, quiet, on_result=keep)
    if opts.shard is not None:
        write_shard(opts.out, plan.config, *opts.shard, tasks, results)
        return plan, None
    return plan, results


def shard_summary(plan, opts: EngineOptions) -> dict:
    k, n = opts.shard
    return {"shard": f"{k}/{n}", "tasks": len(select(plan.tasks, k, n)), "of": len(plan.tasks), "out": str(opts.out)}
