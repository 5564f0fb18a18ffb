"""Dask for real: a `dask scheduler` and two `dask worker` processes on 127.0.0.1 (free ports),
started and stopped by pid here; the same JSON as a local run, even when a worker is killed."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tests_support import require_extra

from test_orchestration import FETCH_ONLY, SMALL, same_bytes

require_extra("distributed", "cluster")

HOST = "127.0.0.1"  # never any other address
BLAS_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def wait_for_port(port: int, proc, timeout: float = 30) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError(f"dask scheduler exited with {proc.returncode}")
        with socket.socket() as s:
            if s.connect_ex((HOST, port)) == 0:
                return
        time.sleep(0.1)
    raise RuntimeError(f"nothing listens on {HOST}:{port} after {timeout} s")


class LocalDask:
    def __init__(self, address, scheduler, workers):
        self.address, self.scheduler, self.workers = address, scheduler, workers


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """One scheduler and two single-threaded workers (no nanny: a worker's pid is the process
    that runs tasks), their BLAS variables unset so the pinning is the workers' own."""
    from distributed import Client

    bin_dir = Path(sys.executable).parent
    logs = tmp_path_factory.mktemp("dask-logs")
    env = {k: v for k, v in os.environ.items() if k not in BLAS_VARS}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(Path(__file__).parent), env.get("PYTHONPATH")]))
    env["DASK_TEMPORARY_DIRECTORY"] = str(logs)  # their dask-scratch-space in the test's own directory
    port = free_port()
    address = f"tcp://{HOST}:{port}"
    procs = []

    def start(name, args):
        out = open(logs / f"{name}.log", "wb")
        proc = subprocess.Popen([str(bin_dir / "dask"), *args], stdout=out, stderr=subprocess.STDOUT, env=env,
                                cwd=str(logs))
        out.close()
        procs.append(proc)
        return proc

    try:
        scheduler = start("scheduler", ["scheduler", "--host", HOST, "--port", str(port), "--no-dashboard",
                                        "--idle-timeout", "600"])
        wait_for_port(port, scheduler)
        workers = [start(f"worker-{i}", ["worker", address, "--host", HOST, "--nthreads", "1", "--no-nanny",
                                         "--no-dashboard", "--name", f"w{i}", "--death-timeout", "60",
                                         "--local-directory", str(logs)])
                   for i in range(2)]
        with Client(address, timeout=20, set_as_default=False) as c:
            c.wait_for_workers(2, timeout=60)
        yield LocalDask(address, scheduler, workers)
    finally:
        # each by its own pid: the workers (disposable) killed, then the scheduler asked to stop
        for proc in reversed(procs):
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL if proc is not procs[0] else signal.SIGTERM)
        for proc in procs:
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)


def flaky(task):
    """A stand-in task function for the failure path (importable by the workers via PYTHONPATH)."""
    if (task.seed, task.index) == (1, 2):
        raise RuntimeError("the gripper's driver crashed")
    return {"key": task.key, "pid": os.getpid()}


def test_a_task_that_raises_on_dask_is_named_and_the_others_finish(dask_cluster):
    from breakfast_cli.base.errors import TasksFailed
    from breakfast_cli.orchestration.blas import thread_settings
    from breakfast_cli.orchestration.dask_engine import DaskEngine
    from breakfast_cli.orchestration.runner import run_tasks
    from breakfast_cli.orchestration.tasks import Task

    tasks = [Task("setup", s, d, (), 0, None) for s in (0, 1) for d in (1, 2, 3)]
    engine = DaskEngine(dask_cluster.address, None)
    try:
        got = []
        with pytest.raises(TasksFailed) as failed:
            run_tasks(tasks, engine, quiet=True, fn=flaky, on_result=lambda t, r: got.append(r["key"]))
        assert failed.value.lines == ["seed 1 day 2: RuntimeError: the gripper's driver crashed"]
        assert sorted(got) == sorted(t.key for t in tasks if (t.seed, t.index) != (1, 2))
        # the workers loaded numpy before any task (distributed imports it) and still run one BLAS thread
        settings = []
        engine.run(tasks[:4], thread_settings, lambda t, r, e: settings.append(r))
        assert {s["pid"] for s in settings} <= {w.pid for w in dask_cluster.workers}
        for s in settings:
            assert s["env"]["OPENBLAS_NUM_THREADS"] == "1"
            assert all(p["num_threads"] == 1 for p in s["pools"])
    finally:
        engine.close()


def kill_a_busy_worker(address, pids, stop, killed):
    """Once a task has finished, SIGKILL one of our workers while it runs a task."""
    from distributed import Client

    with Client(address, timeout=20, set_as_default=False) as c:
        pid_of = c.run(os.getpid)  # worker address -> pid (run in each worker's event loop)
        seen = set()
        while not stop.is_set():
            processing = {addr: set(keys) for addr, keys in c.processing().items()}
            now = set().union(*processing.values()) if processing else set()
            finished = seen - now
            seen |= now
            if finished:
                for addr, keys in processing.items():
                    if keys and pid_of.get(addr) in pids:
                        pid = pid_of[addr]
                        os.kill(pid, signal.SIGKILL)
                        killed.append((pid, sorted(map(str, keys))))
                        return
            time.sleep(0.05)


@pytest.mark.slow
def test_dask_gives_the_local_json_even_when_a_worker_dies(run, dask_cluster, tmp_path):
    preset = tmp_path / "small.yaml"
    preset.write_text(SMALL)
    args = ["simulate-days", "--sim", "--days", "2", "--stm-every", "2", "--seeds", "0..1", "--preset", preset]
    local = run.json(*args)
    assert same_bytes(run.json(*args, "--scheduler", dask_cluster.address), local)

    stop, killed = threading.Event(), []
    watcher = threading.Thread(target=kill_a_busy_worker, daemon=True,
                               args=(dask_cluster.address, {w.pid for w in dask_cluster.workers}, stop, killed))
    watcher.start()
    try:
        survived = run.json(*args, "--scheduler", dask_cluster.address)
    finally:
        stop.set()
        watcher.join(timeout=30)
    assert killed, "no worker was killed mid-run"
    pid, running = killed[0]
    victim = next(w for w in dask_cluster.workers if w.pid == pid)
    assert victim.wait(timeout=10) == -signal.SIGKILL and running  # it died holding a task
    assert same_bytes(survived, local)  # every setup there, once, as computed locally
    assert [len(r["days"]) for r in survived["runs"]] == [2, 2]


@pytest.mark.slow
def test_local_cluster_gives_the_same_json(run, tmp_path):
    preset = tmp_path / "fetch.yaml"
    preset.write_text(FETCH_ONLY)
    args = ["simulate-days", "--sim", "--days", "2", "--seeds", "0..1", "--preset", preset]
    assert same_bytes(run.json(*args, "--scheduler", "local", "--workers", "2"), run.json(*args))


def test_a_local_cluster_leaves_no_scratch_space_behind(tmp_path, monkeypatch):
    """A LocalCluster the project starts keeps its workers' files in a directory of its own and
    removes it: no dask-scratch-space in the current directory (where a `temporary-directory: .`
    config puts it) nor in the temporary directory."""
    import tempfile

    import dask

    from breakfast_cli.orchestration.dask_engine import DaskEngine
    from breakfast_cli.orchestration.tasks import Task

    cwd, tmp = tmp_path / "cwd", tmp_path / "tmp"
    cwd.mkdir()
    tmp.mkdir()
    monkeypatch.chdir(cwd)
    monkeypatch.setenv("TMPDIR", str(tmp))  # the workers' temporary directory ...
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))  # ... and this process's
    monkeypatch.setenv("DASK_TEMPORARY_DIRECTORY", ".")  # the workers' config, as a user's may say
    done = []
    with dask.config.set({"temporary-directory": "."}):
        engine = DaskEngine("local", 1)
        try:
            engine.run([Task("setup", 0, d, (), 0, None) for d in (1, 2)], repr,
                       lambda task, result, error: done.append((task.index, error)))
        finally:
            engine.close()
    assert sorted(done) == [(1, None), (2, None)]
    assert list(cwd.iterdir()) == [] and list(tmp.iterdir()) == []
