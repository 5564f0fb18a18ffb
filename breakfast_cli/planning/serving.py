"""Serving one breakfast: choose it (requested or least-eaten), plan it, optionally execute it, log the day."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.memory import episodic, stm
from breakfast_cli.planning.planner import Step, plan


@dataclass(frozen=True)
class Served:
    breakfast: str
    items: tuple[str, ...]
    reason: str  # requested | least-eaten | surprise
    day: int
    plan: list[Step]
    counts: dict[str, int]  # times eaten in the STM window before this day
    outcome: dict | None = None  # the executor's result (serve --sim), JSON-ready

    def to_json(self) -> dict:
        doc = {
            "breakfast": self.breakfast,
            "items": list(self.items),
            "reason": self.reason,
            "day": self.day,
            "plan": [s.to_json() for s in self.plan],
        }
        return {**doc, **(self.outcome or {})}


# execute(items, steps) -> JSON-ready outcome with at least {"correct": bool}
Execute = Callable[[tuple, list], dict]
# announce(name, items, reason): told the choice before anything is executed (the study page names it)
Announce = Callable[[str, tuple, str], None]


def serve_once(
    state, name: str | None, seed: int | None, k: int | None = None, execute: Execute | None = None,
    announce: Announce | None = None, house=None,
) -> Served:
    """Serve ``name`` (or the least-eaten option), execute it if asked, and log it as the next day.

    Without ``execute``, choice and log happen under one store lock, so two concurrent serves
    never take the same day or both see the same STM counts.  With it (a robot laying the
    table for a minute or more), the lock is held to choose and again to log, not through the
    run: other commands on the store go on meanwhile, days still never collide (a day's number
    is taken when it is logged), and two serves choosing the least-eaten at the same moment
    may choose alike, as two people asking at once would be told the same.  A failed
    execution (bad input) logs nothing: STM records only what was served.  ``house``: the
    house to plan in (a site's mind_scene, `serve --ros --site DIR`), default the state's
    (AppState.plan_house: the store's site, never the scene file when there is one).
    """
    if k is not None:
        stm.check_k(k)
    store, catalog = state.store, state.catalog
    if not episodic.load(store, catalog):  # checked before locking, so a failed serve creates nothing
        raise BreakfastError("no breakfasts are taught yet: teach one with `breakfast teach NAME --items ...`")
    with store.locked():
        memory = episodic.load(store, catalog)
        short = stm.load(store)
        if k is not None:
            short.k = k
        counts = short.counts([b.name for b in memory])
        if name is not None:
            chosen, reason = episodic.find(memory, name), "requested"
        else:
            chosen = episodic.find(memory, stm.least_eaten(counts, seed, short.next_day))
            reason = "least-eaten"
        if execute is None:
            return _carry_out(state, chosen.name, chosen.items, reason, counts, k, None, announce, house)
    # the run outside the lock
    return _carry_out(state, chosen.name, chosen.items, reason, counts, k, execute, announce, house)


def serve_items(state, name: str, items, k: int | None = None, execute: Execute | None = None,
                announce: Announce | None = None, house=None) -> Served:
    """Serve a set that is not in memory (a surprise), logged under ``name``."""
    with state.store.locked():
        short = stm.load(state.store)
        counts = short.counts([b.name for b in episodic.load(state.store, state.catalog)])
        if execute is None:
            return _carry_out(state, name, tuple(items), "surprise", counts, k, None, announce, house)
    return _carry_out(state, name, tuple(items), "surprise", counts, k, execute, announce, house)  # the run outside the lock


def _carry_out(state, name, items, reason, counts, k, execute, announce=None, house=None) -> Served:
    steps = plan(items, state.catalog, house if house is not None else state.plan_house())
    if announce is not None:
        announce(name, tuple(items), reason)
    outcome = execute(items, steps) if execute is not None else None
    correct = None if outcome is None else bool(outcome["correct"])
    day = stm.log_day(state.store, name, items, reason, k, correct=correct)
    return Served(name, tuple(items), reason, day.day, steps, counts, outcome)
