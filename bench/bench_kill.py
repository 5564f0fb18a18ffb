"""SIGKILL at random points of teach, eat, serve and forget (issue 8): every acknowledged write
survives and no store is ever corrupt.

    .venv/bin/python bench/bench_kill.py                  # 200 kills that land while a command runs
    .venv/bin/python bench/bench_kill.py --kills 20

One store; each round starts `python -m breakfast_cli OP ...`, waits a random time drawn around
that command's own duration (measured first, so kills land in the late part of a run, where the
writes are, as often as in start-up), and SIGKILLs it.  A command that exited 0 before the
kill was acknowledged.  After every round the store must read (memory list, stm show), hold
every acknowledged teach that no acknowledged forget removed, none that was acknowledged
forgotten, and at least as many STM days as acknowledged serves and eats (a killed one may or
may not have logged its day).
"""

from __future__ import annotations

import argparse
import json
import random
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def cli(home: Path, *args) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "breakfast_cli", "--home", str(home), *args],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def check(home: Path) -> tuple[set[str] | None, int | None, str]:
    """(names in memory, days logged, fault) read through the CLI, as a user would."""
    m = subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "memory", "list", "--json"],
                       capture_output=True, text=True)
    s = subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "stm", "show", "--json"],
                       capture_output=True, text=True)
    if m.returncode or s.returncode:
        return None, None, (m.stderr + s.stderr).strip()[:300]
    days = json.loads(s.stdout)
    return {b["name"] for b in json.loads(m.stdout)}, days["next_day"] - 1, ""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kills", type=int, default=200, help="kills that land while a command runs")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = random.Random(args.seed)

    from breakfast_cli.house.catalog import load_catalog

    foods, others = load_catalog().foods, load_catalog().names
    sets = [sorted({f, a}) for f in foods for a in others if a != f]
    rng.shuffle(sets)
    with tempfile.TemporaryDirectory(prefix="bench-kill-") as tmp:
        home = Path(tmp) / "store"
        subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "--from-file", "paper-7"],
                       check=True, capture_output=True)
        present = {"milk-in-a-cup", "milk-and-banana", "cereal-with-milk", "banana-cereal", "honey-cereal",
                   "honey-milk", "fruit-plate"}  # acknowledged, not forgotten
        maybe: set[str] = set()  # a killed teach or forget: either state is right
        gone: set[str] = set()  # acknowledged forgotten
        days_ack, days_maybe = 0, 0
        # how long each command takes here, run for real on a copy (kills are drawn around it)
        import shutil

        scratch = Path(tmp) / "calibrate"
        shutil.copytree(home, scratch)
        trial = {"teach": ["teach", "c{}", "--items", "juice,glass"], "eat": ["eat", "fruit-plate"],
                 "serve": ["serve", "--seed", "1"], "forget": ["memory", "forget", "c{}"]}
        durations = {}
        for op in ("teach", "eat", "serve", "forget"):
            ts = []
            for k in range(3):
                t0 = time.perf_counter()
                subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(scratch),
                                *[a.format(k) for a in trial[op]]], capture_output=True)
                ts.append(time.perf_counter() - t0)
            durations[op] = statistics.median(ts)
        landed = ran_out = rounds = applied = 0
        failures: list[str] = []
        counter = 0
        tmp_left = 0
        t_start = time.time()
        while landed < args.kills and rounds < args.kills * 4:
            rounds += 1
            op = rng.choice(["teach", "teach", "eat", "serve", "forget"])
            name = None
            if op == "teach":
                counter += 1
                name = f"k{counter}"
                proc = cli(home, "teach", name, "--items", ",".join(sets[counter % len(sets)]))
            elif op == "eat":
                proc = cli(home, "eat", rng.choice(sorted(present)))
            elif op == "serve":
                proc = cli(home, "serve", "--seed", str(rng.randrange(100)))
            else:
                candidates = sorted(present - {"milk-in-a-cup", "fruit-plate"})  # keep something to eat
                if not candidates:
                    continue
                name = rng.choice(candidates)
                proc = cli(home, "memory", "forget", name)
            time.sleep(rng.uniform(0.2, 1.2) * durations[op])
            if proc.poll() is None:
                proc.send_signal(signal.SIGKILL)
                proc.wait()
                landed += 1
                acknowledged = False
            else:
                ran_out += 1
                acknowledged = proc.returncode == 0
                if proc.returncode != 0:
                    err = proc.stderr.read().strip()
                    if "Traceback" in err or proc.returncode != 2:
                        failures.append(f"{op}: exit {proc.returncode}: {err[-200:]}")
            if op == "teach":
                (present if acknowledged else maybe).add(name)
            elif op == "forget":
                present.discard(name)
                (gone if acknowledged else maybe).add(name)
            elif acknowledged:
                days_ack += 1
            else:
                days_maybe += 1
            names, days, fault = check(home)
            if names is None:
                failures.append(f"store unreadable after {op}: {fault}")
                break
            if present - names:
                failures.append(f"acknowledged writes lost after {op}: {sorted(present - names)}")
            if gone & names:
                failures.append(f"acknowledged forgets undone after {op}: {sorted(gone & names)}")
            if not days_ack <= days <= days_ack + days_maybe:
                failures.append(f"STM has {days} days, acknowledged {days_ack} (+{days_maybe} killed)")
            # what a killed command did is now known: settle it
            for n in list(maybe):
                maybe.discard(n)
                applied += (n in names) == (op == "teach")  # the killed command had already written
                if n in names:
                    present.add(n)
                    gone.discard(n)
                else:
                    gone.add(n)
            applied += days - days_ack if op in ("eat", "serve") and not acknowledged else 0
            days_ack, days_maybe = days, 0
        tmp_left = len([p for p in home.iterdir() if p.name.endswith(".tmp")])
    print(f"bench_kill: {landed} SIGKILLs landed mid-command, {ran_out} commands finished before their kill "
          f"({rounds} rounds, {time.time() - t_start:.0f} s)")
    print(f"  kill delays: 0.2-1.2 x the command's measured duration ({', '.join(f'{k} {v:.2f} s' for k, v in durations.items())})")
    print(f"  killed commands whose write had already landed: {applied} (the rest died before writing)")
    print(f"  temporary files left by killed writers: {tmp_left} (never read; the next write's rename is unaffected)")
    print(f"\n{landed} kills tried, {len(failures)} failed (acknowledged write lost, store unreadable or a traceback)")
    for f in failures[:10]:
        print(f"  FAILED {f}")


if __name__ == "__main__":
    main()
