"""The Dask distributed engine: tasks as futures on a LocalCluster or a running cluster.

dask and distributed are imported here only (the optional extra ``breakfast-cli[cluster]``).
A worker that dies has its tasks rescheduled by the Dask scheduler (up to its
``distributed.scheduler.allowed-failures``, 3 by default); each task's result is taken
once, from its own future, so nothing is lost or counted twice.
"""

from __future__ import annotations

import contextlib
import logging
import os
import uuid

from breakfast_cli.base.errors import BreakfastError

CONNECT_TIMEOUT_S = 5  # the scheduler must answer within this; the whole error comes well inside 10 s
CLIENT_START_S = 15  # connect + handshake + the client's registration, however Dask spends it
WORKER_CHECK_S = 60  # every worker reports its software versions (a cold worker imports numpy, pybullet)
INFO_S = 10  # one question to the scheduler (how many workers)
MISSING = "--scheduler needs Dask: pip install 'breakfast-cli[cluster]'"


@contextlib.contextmanager
def _quiet_dask_logs():
    """distributed logs every failed connection attempt; the user gets one line from us instead."""
    loggers = [logging.getLogger(n) for n in ("distributed", "distributed.client", "distributed.comm",
                                             "distributed.core", "tornado")]
    levels = [lg.level for lg in loggers]
    for lg in loggers:
        lg.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for lg, level in zip(loggers, levels):
            lg.setLevel(level)


def bounded(fn, seconds: float, what: str):
    """``fn()``, or a one-line error when it has not returned within ``seconds`` (it runs on a
    daemon thread, so a call stuck on a silent peer cannot keep the process alive)."""
    import threading

    box: dict = {}

    def call() -> None:
        try:
            box["value"] = fn()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller below
            box["error"] = exc

    thread = threading.Thread(target=call, name="breakfast-bounded", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        raise BreakfastError(f"{what}: no answer within {seconds:g} s")
    if "error" in box:
        raise box["error"]
    return box["value"]


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise BreakfastError(MISSING) from None
    return distributed


class DaskEngine:
    def __init__(self, address: str, workers: int | None):
        distributed = _import_distributed()
        from breakfast_cli.orchestration.blas import worker_env

        self.cluster = None
        self._scratch = None
        if address == "local":
            import tempfile

            n = workers or os.cpu_count() or 1
            # the workers' scratch space in a directory of this run's own, removed at close: left to
            # itself Dask makes dask-scratch-space in the temporary directory (or where its config
            # says, often the current one) and leaves it there
            self._scratch = tempfile.mkdtemp(prefix="breakfast-dask-")
            import dask

            try:
                with dask.config.set({"temporary-directory": self._scratch}):  # the scheduler's, in this process
                    self.cluster = distributed.LocalCluster(
                        n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                        dashboard_address=":0", silence_logs=logging.CRITICAL,
                        env=worker_env(),  # failures come back through futures
                        local_directory=self._scratch)
                self.client = distributed.Client(self.cluster)
            except BaseException:
                self._remove_scratch()
                raise
            self.name = f"a Dask LocalCluster of {n} processes"
        else:
            from breakfast_cli.orchestration.scheduler_address import probe_scheduler

            probe_scheduler(address)  # bounded: a silent or garbage-sending peer is one line here
            with _quiet_dask_logs():
                try:
                    self.client = bounded(lambda: distributed.Client(address, timeout=CONNECT_TIMEOUT_S),
                                          CLIENT_START_S, f"connecting to the Dask scheduler at {address}")
                except (OSError, TimeoutError) as exc:
                    raise BreakfastError(
                        f"cannot reach the Dask scheduler at {address} within {CONNECT_TIMEOUT_S} s "
                        f"({type(exc).__name__}): is `dask scheduler` running there?") from None
            self.name = f"the Dask cluster at {address}"
        self._check_workers()

    def _check_workers(self) -> None:
        """Every connected worker must run the versions this machine runs, or results would differ."""
        from breakfast_cli.orchestration.environment import software_versions

        here = software_versions()
        try:
            theirs = bounded(lambda: self.client.run(software_versions), WORKER_CHECK_S,
                             "asking the Dask workers for their software versions")
        except BreakfastError:
            self.close()
            raise
        except Exception as exc:  # noqa: BLE001 - e.g. breakfast_cli not installed on a worker
            self.close()
            raise BreakfastError(f"a Dask worker cannot run breakfast-cli's tasks ({type(exc).__name__}: {exc}): "
                                 "install the same breakfast-cli on every worker") from None
        for worker, versions in sorted(theirs.items()):
            diff = [f"{k} {versions.get(k)} (here {v})" for k, v in here.items() if versions.get(k) != v]
            if diff:
                self.close()
                hint = ("; start the workers with the environment of docs/reproducibility.md"
                        if versions.get("numerics") != here.get("numerics") else "")
                raise BreakfastError(f"Dask worker {worker} runs {', '.join(diff)}: results would not match{hint}")

    @property
    def workers(self) -> int:
        info = bounded(self.client.scheduler_info, INFO_S, "asking the Dask scheduler for its workers")
        return len(info.get("workers", {}))

    def run(self, tasks, fn, on_done) -> None:
        distributed = _import_distributed()
        if not tasks:
            return
        token = uuid.uuid4().hex[:8]
        keys = [f"breakfast-{t.kind}-seed{t.seed}-{t.index}-{token}" for t in tasks]
        by_key = dict(zip(keys, tasks))
        futures = self.client.map(fn, tasks, key=keys, pure=False)
        for fut in distributed.as_completed(futures):
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - the task's own error, or KilledWorker after retries
                on_done(by_key[fut.key], None, exc)
            else:
                on_done(by_key[fut.key], result, None)
            fut.release()

    def close(self) -> None:
        with _quiet_dask_logs():
            with contextlib.suppress(Exception):
                self.client.close()
            if self.cluster is not None:
                with contextlib.suppress(Exception):
                    self.cluster.close()
        self._remove_scratch()

    def _remove_scratch(self) -> None:
        if self._scratch is not None:
            import shutil

            shutil.rmtree(self._scratch, ignore_errors=True)
            self._scratch = None
