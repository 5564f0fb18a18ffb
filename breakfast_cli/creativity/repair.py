"""Repair: complete a set so that every food's requirements hold, saying why.

The rule (DESIGN.md, "Repair"), made deterministic:

* Find the requirements the set breaks (a food present, none of its
  combinations present).  Fix ONE of them per step: the one with the fewest
  alternatives first (a forced fix before a free choice; then catalog order
  of the food, utensils before foods).  This is why {cereal, milk, spoon}
  gets only a bowl: cereal's only option {bowl, spoon} is added first, and it
  also satisfies milk's {bowl, spoon} alternative, so milk needs no cup.
* Add the combination needing the fewest new items; ties: the one seen most
  often with that food in memory; then the first listed.
* Repeat until nothing is broken.  Every step adds at least one item (a
  broken requirement is missing something from each of its combinations) and
  requirements are monotone (adding items never breaks one), so this stops
  after at most d steps with a valid set.  Foods added by a step bring their
  own rules, which later steps satisfy.

``Repairer.repair_many`` runs this on a whole (N, d) boolean batch at once,
all rows in lock-step, one numpy round per step; ``repair`` is the one-set view
with its explanation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from breakfast_cli.creativity.rules import KnowledgeGraph, describe


@dataclass(frozen=True)
class Addition:
    item: str
    for_: str  # the food whose rule needed it
    rule: str  # e.g. "cereal needs utensils {bowl, spoon}"

    def to_json(self) -> dict:
        return {"item": self.item, "for": self.for_, "rule": self.rule}


class Repairer:
    """The knowledge graph compiled into arrays for batch checks and repairs."""

    def __init__(self, graph: KnowledgeGraph):
        self.graph = graph
        cat = graph.catalog
        d = len(cat)
        reqs = list(graph.requirements())
        # Fix order: fewest alternatives, then catalog order of the food, utensils before foods.
        reqs.sort(key=lambda r: (len(r[2]), cat.index(r[0]), r[1] != "utensils"))
        self.reqs = reqs
        self.req_food = np.array([cat.index(f) for f, _, _ in reqs], dtype=np.int64)
        self.req_text = [describe(f, kind, combos) for f, kind, combos in reqs]
        combo_rows, combo_req, combo_freq = [], [], []
        x = graph.memory.astype(bool)
        for r, (food, _kind, combos) in enumerate(reqs):
            with_food = x[x[:, cat.index(food)]]
            for c in combos:
                row = np.zeros(d, dtype=bool)
                row[[cat.index(i) for i in c]] = True
                combo_rows.append(row)
                combo_req.append(r)
                combo_freq.append(int(with_food[:, row].all(axis=1).sum()))
        k = len(combo_rows)
        self.combos = np.array(combo_rows, dtype=bool).reshape(k, d)
        self.combo_size = self.combos.sum(axis=1).astype(np.int64)
        self.combo_req = np.array(combo_req, dtype=np.int64)
        self.combo_freq = np.array(combo_freq, dtype=np.int64)
        # the combos of requirement r are rows start[r]:start[r + 1]
        self.start = np.searchsorted(self.combo_req, np.arange(len(reqs) + 1))
        # membership[c, r] = 1: combo c is an alternative of requirement r
        self._membership = np.zeros((k, len(reqs)), dtype=np.float32)
        self._membership[np.arange(k), self.combo_req] = 1
        # Choice key inside a requirement, lexicographic: fewer new items, more frequent, first listed.
        fmax = int(self.combo_freq.max(initial=0)) + 1
        self._tie = (fmax - self.combo_freq) * (k + 1) + np.arange(k)
        self._new_weight = fmax * (k + 1) + k + 1
        self._combos_f = np.ascontiguousarray(self.combos.T.astype(np.float32))  # (d, k)
        self._size_f = self.combo_size.astype(np.float32)

    # -- checks -----------------------------------------------------------------------------
    def _present(self, s: np.ndarray) -> np.ndarray:
        """(N, k) float32: number of each combo's items present (exact small integers)."""
        return s.astype(np.float32) @ self._combos_f

    def _broken(self, s: np.ndarray, present: np.ndarray) -> np.ndarray:
        full = (present == self._size_f).astype(np.float32)
        satisfied = (full @ self._membership) > 0
        return s[:, self.req_food] & ~satisfied

    def broken(self, s: np.ndarray) -> np.ndarray:
        """(N, R) bool: requirement r is broken by row n."""
        s = np.asarray(s, dtype=bool)
        if not self.reqs:
            return np.zeros((len(s), 0), dtype=bool)
        return self._broken(s, self._present(s))

    def valid(self, s: np.ndarray) -> np.ndarray:
        """(N,) bool: every requirement of every present food holds."""
        return ~self.broken(s).any(axis=1)

    # -- repair -----------------------------------------------------------------------------
    def repair_many(self, s: np.ndarray, log: bool = False):
        """Repair every row, all rows in lock-step (one numpy round per fix).

        Returns (repaired copy, steps); with log, steps holds per round
        (row indices, requirement index per row, combo index per row)."""
        s = np.array(s, dtype=bool, copy=True)
        steps = []
        if not self.reqs:
            return s, steps
        rows = np.arange(len(s))
        for _ in range(s.shape[1] + 1):
            if len(rows) == 0:
                break
            sub = s[rows]
            present = self._present(sub)
            broken = self._broken(sub, present)
            bad = broken.any(axis=1)
            rows, broken, present = rows[bad], broken[bad], present[bad]
            if len(rows) == 0:
                break
            req = broken.argmax(axis=1)  # the first broken requirement in fix order
            choice = np.empty(len(rows), dtype=np.int64)
            for r in np.unique(req):  # a loop over requirements, not over samples or dimensions
                mine = np.flatnonzero(req == r)
                lo, hi = self.start[r], self.start[r + 1]
                new = self.combo_size[lo:hi] - present[mine, lo:hi].astype(np.int64)
                key = new * self._new_weight + self._tie[lo:hi]
                choice[mine] = lo + key.argmin(axis=1)
            s[rows] |= self.combos[choice]
            if log:
                steps.append((rows.copy(), req, choice))
        else:  # pragma: no cover - impossible: each round adds an item to every row it touches
            raise RuntimeError("repair did not converge")
        return s, steps

    def repair(self, items) -> tuple[tuple[str, ...], list[Addition]]:
        """One set: (repaired items in catalog order, what was added and why)."""
        cat = self.graph.catalog
        row = np.zeros((1, len(cat)), dtype=bool)
        row[0, [cat.index(i) for i in items]] = True
        before = row[0].copy()
        fixed, steps = self.repair_many(row, log=True)
        added, have = [], before
        for _rows, req, choice in steps:
            r, c = int(req[0]), int(choice[0])
            food = self.reqs[r][0]
            for j in np.flatnonzero(self.combos[c] & ~have):
                added.append(Addition(cat.names[j], food, self.req_text[r]))
            have = have | self.combos[c]
        return tuple(cat.names[j] for j in np.flatnonzero(fixed[0])), added
