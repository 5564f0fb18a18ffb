"""Where tasks run: in this process, in a local process pool, or on a Dask cluster.

Every engine runs the same function on the same tasks and reports each one as it ends,
``on_done(task, result, error)``, in whatever order they finish.  Which engine:

    open_engine(None, 1)        this process, one task after another
    open_engine(None, 4)        a pool of 4 local processes (spawned, one BLAS thread each)
    open_engine("local", None)  a Dask LocalCluster, one single-threaded process per core
    open_engine("tcp://h:8786", None)  an existing Dask cluster

Opening an engine is where a cluster is reached, so callers open it before writing
anything (an unreachable scheduler is a one-line error, nothing written).
"""

from __future__ import annotations

import contextlib

from breakfast_cli.base.errors import BreakfastError

def check_engine_options(scheduler: str | None, workers: int | None, shard: str | None) -> str | None:
    """Validate --scheduler/--workers/--shard together; returns the scheduler address (or None)."""
    if workers is not None and workers < 1:
        raise BreakfastError(f"--workers must be at least 1 (got {workers})")
    if scheduler is None:
        return None
    if shard is not None:
        raise BreakfastError("--scheduler and --shard do not go together: a shard runs its part here, a cluster runs it all")
    from breakfast_cli.orchestration.scheduler_address import parse_scheduler

    address = parse_scheduler(scheduler)  # scheme, host and port checked before anything starts
    if address != "local" and workers is not None:
        raise BreakfastError("--workers applies to the local pool and --scheduler local; a cluster at an address has its own workers")
    return address


class InProcess:
    name = "this process"
    workers = 1

    def run(self, tasks, fn, on_done) -> None:
        for task in tasks:
            try:
                result = fn(task)
            except Exception as exc:  # noqa: BLE001 - one task's fault is reported, the rest go on
                on_done(task, None, exc)
            else:
                on_done(task, result, None)


class LocalPool:
    """A pool of spawned processes (never a forked PyBullet client), one BLAS thread each."""

    def __init__(self, workers: int):
        self.workers = workers
        self.name = f"{workers} local processes"

    def run(self, tasks, fn, on_done) -> None:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        from breakfast_cli.orchestration.blas import pin_blas_threads

        if not tasks:
            return
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(self.workers, len(tasks)), mp_context=ctx,
                                 initializer=pin_blas_threads) as pool:
            futures = {pool.submit(fn, task): task for task in tasks}
            for fut in as_completed(futures):
                exc = fut.exception()
                on_done(futures[fut], None if exc else fut.result(), exc)


@contextlib.contextmanager
def open_engine(scheduler: str | None, workers: int | None):
    """The engine for --scheduler/--workers (validated by check_engine_options first)."""
    if scheduler is None:
        yield InProcess() if (workers or 1) == 1 else LocalPool(workers)
        return
    from breakfast_cli.orchestration.dask_engine import DaskEngine

    engine = DaskEngine(scheduler, workers)
    try:
        yield engine
    finally:
        engine.close()
