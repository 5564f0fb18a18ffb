"""Run a list of tasks on an engine: a progress bar over tasks, results by task key, failures.

    results = run_tasks(tasks, engine, quiet=json_out)   # {task.key: result}

A task that raises is reported at once with its seed and day; the others finish; then
TasksFailed (exit 1) lists every failure.  Each task's result is kept once, by its key:
an engine that reported a task twice, or not at all, is a bug caught here.
"""

from __future__ import annotations

from collections import Counter

import typer

from breakfast_cli.base.errors import TasksFailed
from breakfast_cli.orchestration.tasks import run_task


class SeedTally:
    """Seeds done (every task finished), failed (one raised) and remaining, for the bar."""

    def __init__(self, tasks):
        self.left = Counter(t.seed for t in tasks)
        self.failed: set[int] = set()

    def finished(self, task, ok: bool) -> None:
        self.left[task.seed] -= 1
        if not ok:
            self.failed.add(task.seed)

    def describe(self) -> str:
        done = sum(1 for s, n in self.left.items() if n == 0 and s not in self.failed)
        remaining = sum(1 for s, n in self.left.items() if n > 0 and s not in self.failed)
        return f"seeds: {done} done, {len(self.failed)} failed, {remaining} remaining"


def run_tasks(tasks, engine, quiet: bool, fn=run_task, on_result=None) -> dict[str, dict]:
    """Run every task; ``on_result(task, result)`` sees each success as it arrives."""
    from breakfast_cli.base.progress import progress_bar

    results: dict[str, dict] = {}
    failures: list[tuple] = []
    tally = SeedTally(tasks)
    wanted = {t.key for t in tasks}

    with progress_bar(len(tasks), f"{len(tasks)} tasks on {engine.name}", quiet) as tick:
        def on_done(task, result, error) -> None:
            if task.key not in wanted or task.key in results or any(f[0].key == task.key for f in failures):
                raise RuntimeError(f"engine reported {task.label} twice or unasked")
            if error is None:
                results[task.key] = result
                if on_result:
                    on_result(task, result)
            else:
                failures.append((task, f"{type(error).__name__}: {error}"))
                typer.echo(f"failed: {task.label}: {failures[-1][1]}", err=True)
            tally.finished(task, error is None)
            tick(tally.describe())

        engine.run(tasks, fn, on_done)

    if len(results) + len(failures) != len(tasks):
        missing = sorted(wanted - set(results) - {f[0].key for f in failures})
        raise RuntimeError(f"engine never reported {len(missing)} task(s): {', '.join(missing[:5])}")
    if failures:
        seeds = sorted({t.seed for t, _ in failures})
        raise TasksFailed(
            f"{len(failures)} of {len(tasks)} tasks failed (seed{'s' if len(seeds) > 1 else ''} "
            f"{', '.join(map(str, seeds))}); the other {len(results)} finished; nothing was written",
            [f"{t.label}: {why}" for t, why in sorted(failures, key=lambda f: (f[0].seed, f[0].kind, f[0].index))])
    return results
