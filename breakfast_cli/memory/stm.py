"""Short-term memory (paper, "Short-Term Memory"): what was eaten on recent days.

``stm.json`` holds the window size k and the day log.  The whole log is kept
(it is tiny and users like their history); the STM proper is the last k days
of it.  Without a requested name the robot serves argmin M, M = times eaten in
the window per taught option (never eaten counts 0), ties broken by a seeded RNG.
"""

from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass
from datetime import datetime, timezone

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.limits import MAX_DAYS
from breakfast_cli.base.yamlio import SCHEMA_VERSION, check_keys, check_schema
from breakfast_cli.memory.store import Store

FILE = "stm.json"
DEFAULT_K = 5
REASONS = ("requested", "least-eaten", "eaten", "surprise")


@dataclass(frozen=True)
class Day:
    day: int
    breakfast: str
    items: tuple[str, ...]
    reason: str
    at: str = ""
    correct: bool | None = None  # set when the robot really laid the table (serve --sim)

    def to_json(self) -> dict:
        doc = {"day": self.day, "breakfast": self.breakfast, "items": list(self.items), "reason": self.reason, "at": self.at}
        if self.correct is not None:
            doc["correct"] = self.correct
        return doc


@dataclass
class ShortTermMemory:
    k: int
    days: list[Day]

    @property
    def next_day(self) -> int:
        return self.days[-1].day + 1 if self.days else 1

    def window(self) -> list[Day]:
        """The last k days (the STM proper)."""
        start = self.next_day - self.k
        return [d for d in self.days if d.day >= start]

    def counts(self, options) -> dict[str, int]:
        eaten = Counter(d.breakfast for d in self.window())
        return {name: eaten.get(name, 0) for name in options}


def check_k(k) -> int:
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise BreakfastError(f"the STM window must be at least 1 day (got {k})")
    if k > MAX_DAYS:
        raise BreakfastError(f"the STM window must be at most {MAX_DAYS} days (got {k})")
    return k


MAX_DAY_NUMBER = 10**9  # a breakfast a day for 2.7 million years; a 4,300-digit day cannot be printed


def least_eaten(counts: dict[str, int], seed: int | None, day: int) -> str:
    """argmin of times eaten; a tie is broken by an RNG seeded with (seed, day)."""
    if not counts:
        raise BreakfastError("no breakfasts are taught yet: teach one with `breakfast teach`")
    low = min(counts.values())
    tied = sorted(name for name, n in counts.items() if n == low)
    rng = random.Random(f"{seed}:{day}") if seed is not None else random.Random()
    return rng.choice(tied)


def parse_stm(doc, source: str) -> ShortTermMemory:
    if doc is None:
        return ShortTermMemory(DEFAULT_K, [])
    check_schema(doc, source, "k and days")
    check_keys(doc, source, ("schema_version", "k", "days"))
    k = doc.get("k", DEFAULT_K)
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= MAX_DAYS:
        raise BreakfastError(f"{source}: k must be a whole number of days from 1 to {MAX_DAYS}")
    raw = doc.get("days", [])
    if not isinstance(raw, list):
        raise BreakfastError(f"{source}: 'days' must be a list")
    days, last = [], 0
    for i, d in enumerate(raw):
        where = f"{source}: day entry {i + 1}"
        if not isinstance(d, dict):
            raise BreakfastError(f"{where}: must be an object")
        n = d.get("day")
        if isinstance(n, bool) or not isinstance(n, int) or n <= last or n > MAX_DAY_NUMBER:
            raise BreakfastError(f"{where}: 'day' must be an integer above the previous day, at most "
                                 f"{MAX_DAY_NUMBER:,}")
        if not isinstance(d.get("breakfast"), str) or not isinstance(d.get("items", []), list):
            raise BreakfastError(f"{where}: needs a breakfast name and a list of items")
        if d.get("reason") not in REASONS:
            raise BreakfastError(f"{where}: reason must be one of {', '.join(REASONS)}")
        correct = d.get("correct")
        if correct is not None and not isinstance(correct, bool):
            raise BreakfastError(f"{where}: 'correct' must be true or false")
        days.append(Day(n, d["breakfast"], tuple(map(str, d.get("items", []))), d["reason"], str(d.get("at", "")), correct))
        last = n
    return ShortTermMemory(k, days)


def load(store: Store) -> ShortTermMemory:
    return parse_stm(store.read_json(FILE), str(store.path(FILE)))


def save(store: Store, stm: ShortTermMemory) -> None:
    """One day a line: readable, and written by json's C encoder (indent= makes it pure Python,
    the bulk of a long protocol's time)."""
    import json

    days = ",\n  ".join(json.dumps(d.to_json()) for d in stm.days)
    head = json.dumps({"schema_version": SCHEMA_VERSION, "k": stm.k})[:-1]
    store.write_text(FILE, f'{head}, "days": [' + (f"\n  {days}\n" if days else "") + "]}\n")


def log_day(store: Store, breakfast: str, items, reason: str, k: int | None = None, correct: bool | None = None) -> Day:
    """Append the next day to the log (and set k when given), under the lock."""
    with store.locked():
        stm = load(store)
        if k is not None:
            stm.k = check_k(k)
        now = datetime.now(timezone.utc).isoformat(timespec="seconds")
        day = Day(stm.next_day, breakfast, tuple(items), reason, now, correct)
        stm.days.append(day)
        save(store, stm)
    return day
