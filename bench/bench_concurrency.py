"""Concurrent writers on one store (issue 8): 32 processes x 100 teaches of distinct breakfasts,
mixed with serves, eats and forgets; then count what was lost.

    .venv/bin/python bench/bench_concurrency.py                    # 32 x 100
    .venv/bin/python bench/bench_concurrency.py --procs 8 --teaches 20

Each process runs its commands one after another through the CLI (typer's runner, in the
process: the store's cross-process lock is what is under test) and records what was
acknowledged (exit 0).  Afterwards: every acknowledged teach not acknowledged-forgotten must be
in memory and nothing else; the STM log must hold exactly the acknowledged serves and eats, on
days 1..N with none taken twice.
"""

from __future__ import annotations

import argparse
import json
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def distinct_sets(n: int) -> list[list[str]]:
    from breakfast_cli.house.catalog import load_catalog

    import itertools

    cat = load_catalog()
    out = []
    for size in (2, 3, 4):  # sets of 2, then 3, then 4 objects holding a food, in catalog order
        for items in itertools.combinations(cat.names, size):
            if any(cat.get(i).is_food for i in items):
                out.append(list(items))
                if len(out) == n:
                    return out
    raise SystemExit(f"only {len(out)} distinct sets")


def worker(home: str, index: int, teaches: int, sets_path: str, log_path: str, seed: int) -> None:
    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    sets = json.loads(Path(sets_path).read_text())
    rng = random.Random(seed)
    runner = CliRunner()
    log = {"taught": [], "forgotten": [], "served": 0, "eaten": 0, "errors": []}

    def run(*args) -> bool:
        r = runner.invoke(app, ["--home", home, *args])
        if r.exit_code != 0:
            log["errors"].append([list(args), r.exit_code, (r.stderr or "")[-200:],
                                  repr(r.exception) if r.exception and not isinstance(r.exception, SystemExit) else ""])
        return r.exit_code == 0

    for j in range(teaches):
        name = f"p{index}-{j}"
        if run("teach", name, "--items", ",".join(sets[index * teaches + j])):
            log["taught"].append(name)
        mine = [n for n in log["taught"] if n not in log["forgotten"]]
        roll = rng.random()
        if roll < 0.25:
            log["served"] += run("serve", "--seed", str(rng.randrange(1000)))
        elif roll < 0.45 and mine:
            log["eaten"] += run("eat", rng.choice(mine))
        elif roll < 0.55 and mine:
            victim = rng.choice(mine)
            if run("memory", "forget", victim):
                log["forgotten"].append(victim)
    Path(log_path).write_text(json.dumps(log))


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), sys.argv[5], sys.argv[6], int(sys.argv[7]))
        return
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--procs", type=int, default=32)
    ap.add_argument("--teaches", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.memory import episodic, stm
    from breakfast_cli.memory.store import Store

    with tempfile.TemporaryDirectory(prefix="bench-conc-") as tmp:
        root = Path(tmp)
        home = root / "store"
        sets_path = root / "sets.json"
        sets_path.write_text(json.dumps(distinct_sets(args.procs * args.teaches)))
        t0 = time.time()
        procs = [subprocess.Popen([sys.executable, __file__, "--worker", str(home), str(i), str(args.teaches),
                                   str(sets_path), str(root / f"log-{i}.json"), str(args.seed * 1000 + i)])
                 for i in range(args.procs)]
        codes = [p.wait() for p in procs]
        wall = time.time() - t0
        logs = [json.loads((root / f"log-{i}.json").read_text()) for i in range(args.procs) if codes[i] == 0]
        store = Store(home)
        memory = {b.name for b in episodic.load(store, load_catalog())}
        days = stm.load(store).days
        leftovers = [p.name for p in home.iterdir() if p.name.endswith(".tmp")]

    taught = [n for log in logs for n in log["taught"]]
    forgotten = {n for log in logs for n in log["forgotten"]}
    expected = set(taught) - forgotten
    lost = expected - memory
    resurrected = (memory & forgotten)
    unexpected = memory - expected
    served, eaten = sum(log["served"] for log in logs), sum(log["eaten"] for log in logs)
    day_numbers = [d.day for d in days]
    errors = [e for log in logs for e in log["errors"]]
    attempted = args.procs * args.teaches
    print(f"bench_concurrency: {args.procs} processes x {args.teaches} teaches, mixed with serves, eats and forgets "
          f"({wall:.0f} s wall)")
    print(f"  worker processes that crashed: {sum(c != 0 for c in codes)} of {args.procs}")
    print(f"  teaches: {attempted} tried, {len(taught)} acknowledged, {attempted - len(taught)} refused")
    print(f"  forgets acknowledged: {len(forgotten)}; serves: {served}; eats: {eaten}")
    print(f"  memory: {len(expected)} expected, {len(memory)} present; lost {len(lost)}, "
          f"forgotten but back {len(resurrected)}, unexpected {len(unexpected)}")
    print(f"  STM: {served + eaten} acknowledged days, {len(days)} logged; days 1..N without gaps or repeats: "
          f"{day_numbers == list(range(1, len(days) + 1))}")
    print(f"  temporary files left: {len(leftovers)}")
    lost_days = (served + eaten) - len(days)
    failed = len(lost) + len(resurrected) + len(unexpected) + abs(lost_days) + \
        (day_numbers != list(range(1, len(days) + 1))) + sum(c != 0 for c in codes)
    acknowledged = len(taught) + len(forgotten) + served + eaten
    print(f"\n{acknowledged} writes acknowledged, {failed} failed (lost, wrong or crashed); "
          f"commands refused: {len(errors)}")
    for e in errors[:5]:
        print(f"  refused: {e}")


if __name__ == "__main__":
    main()
