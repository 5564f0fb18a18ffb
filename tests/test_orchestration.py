"""Schedule first, then (seed, day) tasks: the same JSON in-process, in the pool and from shards;
bad input for --shard/--scheduler/merge; failing tasks.  Dask's own tests are in test_cluster.py."""

from __future__ import annotations

import json
import time

import pytest

from conftest import snapshot

# Small breakfasts keep a setup to a few seconds: one graspable object, or none (user fetch only).
SMALL = """schema_version: 1
breakfasts:
  - {name: an-apple, items: [apple]}
  - {name: an-orange, items: [orange]}
  - {name: a-banana, items: [banana]}
"""
# No graspable object at all: a setup is a world built, the user asked to fetch, scored (< 1 s).
FETCH_ONLY = """schema_version: 1
breakfasts:
  - {name: banana, items: [banana]}
  - {name: banana-bowl, items: [banana, bowl]}
"""


def strip_wall(doc):
    """The JSON minus timings, wall and CPU (the one thing allowed to differ between runs)."""
    if isinstance(doc, dict):
        return {k: strip_wall(v) for k, v in doc.items()
                if k not in ("wall_seconds", "median_wall_seconds", "speedup_vs_paper", "port_cpu_seconds")
                and not k.endswith("cpu_seconds")}  # the setup's, the world's and the mind's CPU
    if isinstance(doc, list):
        return [strip_wall(v) for v in doc]
    return doc


def same_bytes(a, b) -> bool:
    return json.dumps(strip_wall(a), indent=2) == json.dumps(strip_wall(b), indent=2)


@pytest.fixture
def small_preset(tmp_path):
    p = tmp_path / "small.yaml"
    p.write_text(SMALL)
    return p


@pytest.fixture
def fetch_preset(tmp_path):
    p = tmp_path / "fetch.yaml"
    p.write_text(FETCH_ONLY)
    return p


def legacy_protocol(preset, seeds, days, stm_every, k):
    """Experiment 1 as it ran before tasks: each seed's days in turn, the robot executing inside
    serve_once (the old run_seed loop, kept here as the reference)."""
    import random
    import tempfile
    from pathlib import Path

    from breakfast_cli.experiments.sim_days import day_seed, sim_executor
    from breakfast_cli.memory import episodic
    from breakfast_cli.planning.serving import serve_once
    from breakfast_cli.sessions.app_state import AppState
    from breakfast_cli.sessions.episode import default_detector

    base = AppState()
    detect = default_detector(base.catalog)
    runs = []
    for seed in seeds:
        with tempfile.TemporaryDirectory() as tmp:
            state = base.with_home(Path(tmp))
            memory = episodic.load_preset(preset, state.catalog)
            episodic.teach(state.store, state.catalog, memory)
            names, rng, out = [b.name for b in memory], random.Random(seed), []
            for day in range(1, days + 1):
                requested = None if day % stm_every == 0 else rng.choice(names)
                doc = serve_once(state, requested, seed, k, execute=sim_executor(state, day_seed(seed, day), None, detect)).to_json()
                doc.pop("plan")
                out.append(doc)
            runs.append(out)
    return runs


@pytest.mark.slow
def test_tasks_give_the_old_protocol_here_in_the_pool_and_from_shards(run, small_preset, tmp_path):
    args = ["simulate-days", "--sim", "--days", "2", "--stm-every", "2", "--seeds", "0..1", "--preset", small_preset]
    one = run.json(*args)
    old = legacy_protocol(small_preset, [0, 1], 2, 2, 5)
    assert same_bytes([r["days"] for r in one["runs"]], old)
    assert [d["reason"] for d in one["runs"][0]["days"]] == ["requested", "least-eaten"]
    # shard 1 of 2 on the local pool (2 processes), shard 2 here; merged = one run
    s1, s2, merged = tmp_path / "s1.json", tmp_path / "s2.json", tmp_path / "merged"
    assert run.json(*args, "--shard", "1/2", "--out", s1, "--workers", "2")["tasks"] == 2
    run(*args, "--shard", "2/2", "--out", s2)
    doc = run.json("reproduce", "merge", s1, s2, "--out", merged)
    assert same_bytes(doc, one)
    assert json.loads((merged / "results.json").read_text()) == doc
    # the same results whatever order the shards come in
    assert run.json("reproduce", "merge", s2, s1, "--out", tmp_path / "again") == doc


@pytest.mark.slow
def test_merge_names_a_missing_or_duplicated_shard_and_a_mismatch(run, fetch_preset, tmp_path):
    args = ["simulate-days", "--sim", "--days", "2", "--seeds", "0..1", "--preset", fetch_preset]
    s1, s2, s3, other = (tmp_path / f"{n}.json" for n in ("s1", "s2", "s3", "other"))
    run(*args, "--shard", "1/3", "--out", s1)
    run(*args, "--shard", "2/3", "--out", s2)
    run(*args, "--shard", "3/3", "--out", s3)
    run("simulate-days", "--sim", "--days", "3", "--seeds", "0..1", "--preset", fetch_preset, "--shard", "1/1", "--out", other)
    out = tmp_path / "merged"

    def refused(*shards) -> str:
        err = run("reproduce", "merge", *shards, "--out", out, code=2).stderr
        assert not out.exists()
        return err

    # tasks in order: seed 0 days 1-2, seed 1 days 1-2; shard 2/3 holds seed 0 day 2
    assert "missing shard" in (err := refused(s1, s3)) and "seed 0 day 2" in err
    assert "duplicated shard" in (err := refused(s1, s2, s3, s2)) and "seed 0 day 2" in err
    assert "days: 2 vs 3" in refused(s1, s2, s3, other)

    def tampered(name, edit):
        doc = json.loads(s2.read_text())
        edit(doc["config"])
        path = tmp_path / name
        path.write_text(json.dumps(doc))
        return path

    pybullet = tampered("pyb.json", lambda c: c["environment"].update(pybullet="0.0.1"))
    assert "pybullet version" in refused(s1, pybullet, s3)
    options = tampered("opts.json", lambda c: c.update(setup_options={"robot": "ideal"}))
    assert "setup_options" in refused(s1, options, s3)
    preset = tampered("preset.json", lambda c: c.update(preset="paper-7"))
    assert "preset" in refused(s1, preset, s3)
    (tmp_path / "junk.json").write_text("{}")
    assert "not a breakfast-cli shard" in refused(tmp_path / "junk.json")
    assert "no such shard" in refused(tmp_path / "nope.json")
    doc = run.json("reproduce", "merge", s1, s2, s3, "--out", out)
    assert [d["day"] for d in doc["runs"][1]["days"]] == [1, 2]


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--shard", "0/4", "--out", "OUT"], "K must be between 1 and 4"),
        (["--shard", "5/4", "--out", "OUT"], "K must be between 1 and 4"),
        (["--shard", "a/b", "--out", "OUT"], "must look like K/N"),
        (["--shard", "1/0", "--out", "OUT"], "N must be at least 1"),
        (["--shard", "1/2"], "needs --out"),
        (["--out", "OUT"], "--out needs --shard"),
        (["--scheduler", "local", "--shard", "1/2", "--out", "OUT"], "do not go together"),
        (["--scheduler", "not an address"], "--scheduler must be"),
        (["--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"], "has its own workers"),
        (["--workers", "0"], "--workers must be at least 1"),
    ],
)
def test_engine_and_shard_bad_input(run, taught, tmp_path, extra, message):
    out = tmp_path / "shard.json"
    before = snapshot(taught)
    args = [str(out) if a == "OUT" else a for a in extra]
    for command in (["simulate-days", "--sim"], ["reproduce", "table2"]):
        assert message in run(*command, *args, code=2).stderr
    assert not out.exists() and snapshot(taught) == before


def test_reproduce_all_shard_out_must_be_a_file(run, tmp_path):
    assert "is a directory" in run("reproduce", "all", "--shard", "1/2", "--out", tmp_path, "--robot", "ideal",
                                   "--household", "tidy", code=2).stderr
    assert "give --robot and --household with --shard" in run("reproduce", "all", "--shard", "1/2", "--out",
                                                              tmp_path / "s.json", code=2).stderr


def test_unreachable_scheduler_fails_fast_and_writes_nothing(run, tmp_path):
    import socket

    with socket.socket() as s:  # a free port that nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "report"
    t0 = time.monotonic()
    err = run("reproduce", "all", "--seeds", "0..0", "--days", "1", "--scheduler", f"tcp://127.0.0.1:{port}", "--out", out, code=2).stderr
    assert time.monotonic() - t0 < 10
    assert "cannot reach the Dask scheduler" in err and not out.exists()


def test_missing_cluster_extra_names_it(run, monkeypatch, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # what an install without the extra sees
    err = run("simulate-days", "--sim", "--scheduler", "local", code=2).stderr
    assert "pip install 'breakfast-cli[cluster]'" in err


def test_a_failing_task_is_named_the_others_finish_exit_1(run, fetch_preset, tmp_path, monkeypatch):
    import breakfast_cli.sessions.episode as executor
    from breakfast_cli.experiments.sim_days import day_seed

    real, ran = executor.run_setup, []

    def run_setup(items, seed=0, **kw):
        ran.append(seed)
        if seed == day_seed(1, 2):
            raise RuntimeError("the arm's controller crashed")
        return real(items, seed=seed, **kw)

    monkeypatch.setattr(executor, "run_setup", run_setup)
    out = tmp_path / "s.json"
    res = run("simulate-days", "--sim", "--days", "3", "--seeds", "0..1", "--preset", fetch_preset,
              "--shard", "1/1", "--out", out, code=1)
    assert "seed 1 day 2: RuntimeError: the arm's controller crashed" in res.stderr
    assert "1 of 6 tasks failed (seed 1)" in res.stderr and "nothing was written" in res.stderr
    assert sorted(ran) == sorted(day_seed(s, d) for s in (0, 1) for d in (1, 2, 3))  # the others ran
    assert not out.exists()


def test_pool_workers_run_one_blas_thread_and_report_failures():
    """The local pool's spawned workers: BLAS pinned before numpy loads; a raising task is one failure."""
    from breakfast_cli.orchestration.blas import thread_settings
    from breakfast_cli.orchestration.engines import LocalPool
    from breakfast_cli.orchestration.tasks import Task

    tasks = [Task("setup", s, 1, (), 0, None) for s in (0, 1)]
    seen = []
    LocalPool(2).run(tasks, thread_settings, lambda t, r, e: seen.append((t.seed, r, e)))
    assert len(seen) == 2 and all(e is None for _, _, e in seen)
    for _, r, _ in seen:
        assert r["env"] == {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
        assert r["numpy_loaded_first"] is False
        assert r["pools"] is None or all(p["num_threads"] == 1 for p in r["pools"])


def test_detector_is_loaded_once_per_process():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.orchestration.tasks import cached_detector

    assert cached_detector(load_catalog()) is cached_detector(load_catalog())


def test_progress_tally_and_shard_parts():
    from breakfast_cli.orchestration.runner import SeedTally
    from breakfast_cli.orchestration.shards import describe_keys, select
    from breakfast_cli.orchestration.tasks import Task

    tasks = [Task("setup", s, d, (), 0, None) for s in (0, 1, 2) for d in (1, 2)]
    tally = SeedTally(tasks)
    for t, ok in ((tasks[0], True), (tasks[1], True), (tasks[2], False)):
        tally.finished(t, ok)
    assert tally.describe() == "seeds: 1 done, 1 failed, 1 remaining"
    parts = [select(tasks, k, 4) for k in (1, 2, 3, 4)]
    assert sorted(t.key for p in parts for t in p) == sorted(t.key for t in tasks)  # disjoint, complete
    assert describe_keys(["setup/1/2", "setup/1/3", "setup/1/5", "teach/0/0"]) == "seed 0 teaching trial 1; seed 1 days 2-3, 5"
