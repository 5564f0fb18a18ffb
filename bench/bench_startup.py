"""Wall time of `breakfast --help` and symbolic `breakfast serve`, beside `python -c pass`.

Run: .venv/bin/python bench/bench_startup.py [--repeat N]
All three are measured in the same run, interleaved, so the ratios compare like with like.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def wall(cmd) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args()
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        home = Path(tmp) / "home"
        cli = [py, "-m", "breakfast_cli", "--home", str(home)]
        subprocess.run([*cli, "teach", "--from-file", "paper-7"], check=True, stdout=subprocess.DEVNULL)
        cases = {
            "python -c pass": [py, "-c", "pass"],
            "breakfast --help": [py, "-m", "breakfast_cli", "--help"],
            "breakfast serve": [*cli, "serve", "--seed", "0"],
            "breakfast serve NAME --json": [*cli, "serve", "honey-milk", "--json"],
        }
        times = {name: [] for name in cases}
        for _ in range(args.repeat):
            for name, cmd in cases.items():
                times[name].append(wall(cmd))
    base = statistics.median(times["python -c pass"])
    print(f"{'command':32s} {'median s':>9s} {'p90 s':>7s} {'x python':>9s}")
    for name, ts in times.items():
        ts = sorted(ts)
        med = statistics.median(ts)
        print(f"{name:32s} {med:9.3f} {ts[int(0.9 * (len(ts) - 1))]:7.3f} {med / base:9.1f}")
    print(f"(n = {args.repeat} runs each, interleaved; targets: --help < 0.25 s, serve < 0.4 s)")


if __name__ == "__main__":
    main()
