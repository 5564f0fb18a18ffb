"""What the bench scripts share: which checkout they import, seeds, the setups they run, timing.

    from _common import ROOT, use_checkout, seeds, checkout, checkout_env, BREAKFASTS, random_four, best_of

    tree = use_checkout()          # --tree DIR (read before argparse) or this checkout, first on sys.path
    seeds("0..9"), seeds("1,4,9")  # a --seeds value: a range A..B (both ends in) or a list
    checkout(path)                 # a checkout's root, or SystemExit naming what is missing
    checkout_env(tree)             # os.environ with PYTHONPATH=tree: a child process imports that code
    random_four(catalog, scene, 3) # a seeded random four of the graspable objects (bench_speed's setups)
    best_of(fn, 5)                 # the least wall seconds of five calls

A bench compares two versions of the code side by side by importing each from its own git
worktree (`git worktree add /tmp/before <commit>`, nothing installed there): in this process
with `--tree`, or in child processes with checkout_env.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# Five four-object breakfasts (a drink and its vessel, two foods): bench_setup's and
# bench_localisation's fixed setups.
BREAKFASTS = [
    ["milk", "cup", "cereal", "apple"],
    ["honey", "milk", "cup", "orange"],
    ["juice", "glass", "bread", "butter"],
    ["coffee", "mug", "yogurt", "granola"],
    ["tea", "mug", "jam", "cheese"],
]


def checkout(path) -> Path:
    """The root of a checkout holding the breakfast_cli package; SystemExit(2) with one line if not."""
    root = Path(path).resolve()
    if not (root / "breakfast_cli").is_dir():
        print(f"error: {root} holds no breakfast_cli package", file=sys.stderr)
        raise SystemExit(2)
    return root


def use_checkout(argv=None) -> Path:
    """Put the checkout to measure first on sys.path: `--tree DIR` if the command line names one
    (read here, before argparse, because the package must be importable first), else this one."""
    argv = sys.argv[1:] if argv is None else argv
    tree = checkout(argv[argv.index("--tree") + 1]) if "--tree" in argv[:-1] else ROOT
    sys.path.insert(0, str(tree))
    return tree


def checkout_env(tree) -> dict:
    """The environment for a child process that imports breakfast_cli from `tree`."""
    return dict(os.environ, PYTHONPATH=str(checkout(tree)))


def run_breakfast_json(args: list[str], code=None, what: str = "simulate-days") -> dict:
    """`breakfast ARGS` (ending in --json) in a child process with a temporary store, importing the
    package from checkout `code` (default: this one); its document plus "_cpu_s" (the child's CPU
    seconds) and "_wall_s".  A failure is SystemExit naming `what`."""
    import json
    import resource
    import subprocess
    import tempfile

    env = dict(os.environ)
    if code is not None:
        env["PYTHONPATH"] = str(code)
    with tempfile.TemporaryDirectory() as home:
        env["BREAKFAST_HOME"] = home
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.monotonic()
        proc = subprocess.run([sys.executable, "-c", "from breakfast_cli.command_line.entry import main; main()",
                               *args], capture_output=True, text=True, env=env, cwd=str(code or ROOT))
        wall = time.monotonic() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"error: {what} failed: {proc.stderr.strip()[-400:]}")
    doc = json.loads(proc.stdout)
    doc["_cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    doc["_wall_s"] = wall
    return doc


def seeds(text: str) -> list[int]:
    """A --seeds value: "A..B" (A to B, both in) or "a,b,c"."""
    if ".." in text:
        lo, hi = (int(v) for v in text.split(".."))
        return list(range(lo, hi + 1))
    return [int(v) for v in text.split(",")]


def random_four(catalog, scene, seed: int) -> list[str]:
    """A seeded random four of the catalog's graspable objects placed in the scene (sorted)."""
    import numpy as np

    graspable = [o.name for o in catalog.objects if o.graspable and o.name in scene.objects]
    return sorted(np.random.default_rng(10_000 + seed).choice(graspable, 4, replace=False).tolist())


def best_of(fn, repeat: int) -> float:
    """The least wall seconds of `repeat` calls of fn()."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)
