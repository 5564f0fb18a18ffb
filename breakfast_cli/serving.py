"""Serving one breakfast: choose it (requested or least-eaten), plan it, log the day."""

from __future__ import annotations

from dataclasses import dataclass

from breakfast_cli.errors import BreakfastError
from breakfast_cli.memory import episodic, stm
from breakfast_cli.planning.planner import Step, plan


@dataclass(frozen=True)
class Served:
    breakfast: str
    items: tuple[str, ...]
    reason: str  # requested | least-eaten
    day: int
    plan: list[Step]
    counts: dict[str, int]  # times eaten in the STM window before this day

    def to_json(self) -> dict:
        return {
            "breakfast": self.breakfast,
            "items": list(self.items),
            "reason": self.reason,
            "day": self.day,
            "plan": [s.to_json() for s in self.plan],
        }


def serve_once(state, name: str | None, seed: int | None, k: int | None = None, log: bool = True) -> Served:
    """Serve ``name`` (or the least-eaten option) and log it as the next day.

    Choice and log happen under one store lock, so two concurrent serves never
    take the same day or both see the same STM counts.
    """
    if k is not None:
        stm.check_k(k)
    store, catalog, scene = state.store, state.catalog, state.scene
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
        steps = plan(chosen.items, catalog, scene)
        day = stm.log_day(store, chosen.name, chosen.items, reason, k) if log else None
    return Served(chosen.name, chosen.items, reason, day.day if day else short.next_day, steps, counts)
