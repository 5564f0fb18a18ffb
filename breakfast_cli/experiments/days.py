"""Experiment 1's multi-day protocol, symbolically (paper, "Experiment 1").

Every ``stm_every``-th day no name is given and STM picks the least-eaten
option; on the other days a seeded random taught breakfast is requested.
"""

from __future__ import annotations

import random

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_DAYS
from breakfast_cli.memory import episodic
from breakfast_cli.planning.serving import Served, serve_once


def check_protocol(days: int, stm_every: int) -> None:
    if days < 1:
        raise BreakfastError(f"--days must be at least 1 (got {days})")
    if days > MAX_DAYS:
        raise BreakfastError(f"--days must be at most {MAX_DAYS} (got {days})")
    if stm_every < 1:
        raise BreakfastError(f"--stm-every must be at least 1 (got {stm_every})")
    if stm_every > MAX_DAYS:
        raise BreakfastError(f"--stm-every must be at most {MAX_DAYS} (got {stm_every})")


def run_days(state, days: int, stm_every: int, k: int, seed: int) -> list[Served]:
    check_protocol(days, stm_every)
    names = [b.name for b in episodic.load(state.store, state.catalog)]
    if not names:
        raise BreakfastError("no breakfasts are taught: pass --preset or teach some first")
    rng = random.Random(seed)
    served = []
    for day in range(1, days + 1):
        requested = None if day % stm_every == 0 else rng.choice(names)
        served.append(serve_once(state, requested, seed, k))
    return served


def summary(days: list[dict], names: list[str]) -> dict[str, dict[str, int]]:
    """Per breakfast: times chosen and chosen by STM, and times set up correctly when the
    days carry a robot's outcome (``correct``, from --sim)."""
    with_outcome = any("correct" in d for d in days)
    blank = lambda: {"chosen": 0, "by_stm": 0, **({"correct": 0} if with_outcome else {})}  # noqa: E731
    out = {n: blank() for n in names}
    for d in days:
        row = out.setdefault(d["breakfast"], blank())
        row["chosen"] += 1
        row["by_stm"] += d["reason"] == "least-eaten"
        if with_outcome:
            row["correct"] += bool(d.get("correct"))
    return out
