"""Creating new breakfasts: sample -> threshold -> novelty check -> repair.

``Creator`` holds everything learned from one memory (the Gaussian, the
knowledge graph, its compiled repairer).  ``Creator.classify`` runs the
pipeline on a whole batch of raw samples with numpy; ``surprise()`` is the
library call behind ``breakfast surprise`` (and issue 5's ``surprise --sim``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.creativity.repair import Addition, Repairer
from breakfast_cli.creativity.rules import learn_rules
from breakfast_cli.creativity.sampler import DEFAULT_JITTER, GaussianSampler, check_jitter, row_keys
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.memory.encoding import encode_many

MAX_ATTEMPTS = 20_000  # raw samples drawn per requested surprise before giving up
# raw samples drawn at a time by surprise(), doubling from FIRST_BATCH to BATCH (any sizes give the
# same output: rows are used in order, and numpy draws the same normals however they are split)
FIRST_BATCH = 256
BATCH = 16384


@dataclass(frozen=True)
class Surprise:
    items: tuple[str, ...]  # the new breakfast, catalog order
    sampled: tuple[str, ...]  # the thresholded pseudo-LV before repair
    added: tuple[Addition, ...]  # what repair added, and for which rule
    attempts: int  # raw samples drawn for this one (1 = the first was accepted)
    rejected: dict = field(default_factory=dict, compare=False)  # why the other attempts were dropped

    def to_json(self) -> dict:
        return {
            "items": list(self.items),
            "sampled": list(self.sampled),
            "added": [a.to_json() for a in self.added],
            "attempts": self.attempts,
        }


@dataclass
class Batch:
    """Outcome of the pipeline on N raw samples (all arrays have length N)."""

    raw: np.ndarray  # (N, d) bool thresholded pseudo-LVs
    same: np.ndarray  # raw set equals a stored breakfast (discarded)
    no_food: np.ndarray  # raw set holds no food (empty or utensils only; discarded)
    invalid: np.ndarray  # candidate broke a rule and was repaired
    final: np.ndarray  # (N, d) bool repaired sets (meaningful for candidates)
    final_in_memory: np.ndarray  # candidate whose repaired set is a stored breakfast
    keys: np.ndarray  # row keys of final

    @property
    def candidate(self) -> np.ndarray:
        return ~self.same & ~self.no_food

    @property
    def new(self) -> np.ndarray:
        return self.candidate & ~self.final_in_memory

    def counts(self) -> dict:
        new = self.new
        distinct = len(np.unique(self.keys[new])) if new.any() else 0
        return {
            "same_as_memory": int(self.same.sum()),
            "invalid_repaired": int(self.invalid.sum()),
            "duplicates": int(new.sum()) - distinct,
            "distinct_new": distinct,
            "no_food": int(self.no_food.sum()),
            "repaired_into_memory": int((self.candidate & self.final_in_memory).sum()),
        }


def _item_tuples(memory) -> list[tuple[str, ...]]:
    return [tuple(getattr(b, "items", b)) for b in memory]


class Creator:
    """Everything learned from one memory for creating breakfasts."""

    def __init__(self, memory, catalog: Catalog, jitter: float = DEFAULT_JITTER, rules_memory=None):
        """``rules_memory``: the breakfasts the is_required rules are learned from when not all
        of ``memory`` (surprise --rules-from taught: accepted surprises feed the Gaussian and the
        novelty check, not the rules)."""
        items = _item_tuples(memory)
        if not items:
            raise BreakfastError("no breakfasts are taught yet: teach some first (e.g. `breakfast teach --from-file paper-7`)")
        self.catalog = catalog
        self.memory = [catalog.canonical(i) for i in items]
        self.lvs = encode_many(self.memory, catalog)
        self.graph = learn_rules(self.lvs if rules_memory is None else _item_tuples(rules_memory), catalog)
        self.repairer = Repairer(self.graph)
        self.sampler = GaussianSampler(self.lvs, check_jitter(jitter))
        self.memory_keys = np.unique(row_keys(self.lvs > 0.5))
        self.food_mask = np.array([o.is_food for o in catalog.objects])

    def classify(self, raw: np.ndarray) -> Batch:
        """The pipeline on a batch.  Work is done once per distinct raw set (samples repeat a
        lot: a few thousand distinct sets in 200,000 draws) and scattered back."""
        raw = np.asarray(raw, dtype=bool)
        raw_keys = row_keys(raw)
        _, first, inverse = np.unique(raw_keys, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1)
        u_raw, u_keys = raw[first], raw_keys[first]
        u_same = np.isin(u_keys, self.memory_keys)
        u_no_food = ~u_same & ~u_raw[:, self.food_mask].any(axis=1)
        u_cand = ~u_same & ~u_no_food
        u_invalid = np.zeros(len(u_raw), dtype=bool)
        u_final = u_raw.copy()
        if u_cand.any():
            sub = u_raw[u_cand]
            fixed = self.repairer.repair_many(sub)[0]
            u_invalid[u_cand] = (fixed != sub).any(axis=1)  # repair adds to a set iff it broke a rule
            u_final[u_cand] = fixed
        u_final_keys = row_keys(u_final)
        u_final_in_memory = u_cand & np.isin(u_final_keys, self.memory_keys)
        return Batch(
            raw,
            u_same[inverse],
            u_no_food[inverse],
            u_invalid[inverse],
            u_final[inverse],
            u_final_in_memory[inverse],
            u_final_keys[inverse],
        )

    def run(self, n: int, rng: np.random.Generator) -> Batch:
        return self.classify(self.sampler.sample_sets(n, rng))

    def names(self, row) -> tuple[str, ...]:
        return tuple(self.catalog.names[j] for j in np.flatnonzero(row))

    def reachable_new(self, exclude=()) -> int | None:
        """How many distinct new breakfasts this memory can ever give (creativity/reachable.py),
        less the sets in ``exclude`` that would count (the user's rejected ones): exact for a
        jitter > 0, an upper bound for 0; None when too many to count."""
        from breakfast_cli.creativity.reachable import count_valid_new

        support = [n for n, on in zip(self.catalog.names, self.sampler.support) if on]
        total = count_valid_new(self.graph, support, self.memory, self.catalog)
        if total is None or not exclude:
            return total
        taught = set(self.memory)
        counted = {s for s in (self.catalog.canonical(e) for e in exclude)
                   if s not in taught and set(s) <= set(support) and any(self.catalog.get(n).is_food for n in s)
                   and not self.repairer.repair(s)[1]}  # repair adds nothing: valid as it is
        return total - len(counted)


class Found(list):
    """surprise()'s result: a list of Surprise, with what the memory can give at all.

    ``reachable``: the exact number of distinct new breakfasts this memory can give, when it is
    known and small enough to matter (else None); ``note``: a warning for stderr when fewer were
    found than asked for (the command still succeeds with the ones found)."""

    reachable: int | None = None
    note: str | None = None


def surprise(
    memory,
    catalog: Catalog,
    seed: int | None = None,
    count: int = 1,
    jitter: float = DEFAULT_JITTER,
    max_attempts: int = MAX_ATTEMPTS,
    rules_memory=None,
    exclude=(),
) -> Found:
    """``count`` distinct new breakfasts: never in memory, each with a food, each valid
    under the memory's knowledge graph (learned from ``rules_memory`` when given), and
    none of the item sets in ``exclude`` (those the user rejected).  ``memory`` is a list
    of item tuples (or Breakfasts).

    Sampling stops when ``max_attempts`` raw samples in a row bring nothing new.  When the
    memory can give fewer than ``count`` (Creator.reachable_new, less the rejected sets) it
    aims for all of them and says so in ``note``; when fewer than asked for are found, the
    ones found are returned with a ``note`` (the command prints it on stderr and succeeds).
    Raises BreakfastError when the memory can give nothing new at all, or nothing new was found."""
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise BreakfastError(f"--count must be a whole number >= 1 (got {count})")
    if max_attempts < 1:
        raise BreakfastError(f"max_attempts must be >= 1 (got {max_attempts})")
    creator = Creator(memory, catalog, jitter, rules_memory)
    refused = set(row_keys(encode_many([catalog.canonical(e) for e in exclude], catalog) > 0.5)) if exclude else set()
    reachable = creator.reachable_new(exclude)
    n_objects = int(creator.sampler.support.sum())
    taught = f"{len(creator.memory)} taught breakfast{'s' if len(creator.memory) != 1 else ''} over {n_objects} objects"
    skipped = f"; {len(refused)} set(s) you rejected are skipped (`breakfast memory rejected`)" if refused else ""
    if reachable == 0:
        raise BreakfastError(
            f"no new breakfast is reachable from this memory: every valid set of its {taught} is taught already "
            "(a new one needs objects combined in a way the learned rules allow); teach more breakfasts" + skipped)
    limited = reachable is not None and reachable < count
    target = reachable if limited else count
    rng = np.random.default_rng(seed)
    out = Found()
    out.reachable = reachable
    seen: set = set()
    attempts = drawn = 0  # raw samples since the last surprise; in all
    why = {"same_as_memory": 0, "no_food": 0, "repaired_into_memory": 0, "duplicate": 0, "rejected_by_user": 0}
    refused_keys = np.array(sorted(refused), dtype=creator.memory_keys.dtype) if refused else None
    reasons = ("same_as_memory", "no_food", "repaired_into_memory")

    def skip(b, lo: int, hi: int) -> bool:
        """Rows lo..hi-1 of a batch give nothing: count why (vectorised: most rows do not), up
        to the stall limit; True when the limit was reached.  A new row not taken repeats a
        surprise already found (a duplicate) or a set the user rejected."""
        nonlocal attempts, drawn
        stalled = attempts + (hi - lo) >= max_attempts
        hi = min(hi, lo + max_attempts - attempts)
        new = b.new[lo:hi]
        code = np.where(b.same[lo:hi], 0, np.where(b.no_food[lo:hi], 1, 2))[~new]
        for r, c in zip(reasons, np.bincount(code, minlength=3)):
            why[r] += int(c)
        rejected = new & np.isin(b.keys[lo:hi], refused_keys) if refused else np.zeros_like(new)
        why["rejected_by_user"] += int(rejected.sum())
        why["duplicate"] += int((new & ~rejected).sum())
        attempts += hi - lo
        drawn += hi - lo
        return stalled

    batch, stalled = FIRST_BATCH, False
    while len(out) < target and not stalled:
        b = creator.run(batch, rng)  # rows are used in order: the batch sizes never change the output
        # the rows that give a surprise: new, not found before, the first of their set in this batch
        new_rows = np.flatnonzero(b.new)
        keys = b.keys[new_rows]
        taken = seen | refused
        fresh = ~np.isin(keys, np.array(list(taken), dtype=keys.dtype)) if taken else np.ones(len(keys), bool)
        _, first = np.unique(keys[fresh], return_index=True)
        pos = 0
        for row in (int(r) for r in new_rows[fresh][np.sort(first)]):
            if row > pos and skip(b, pos, row):
                stalled = True
                break
            pos = row + 1
            attempts += 1
            drawn += 1
            seen.add(b.keys[row])
            sampled = creator.names(b.raw[row])
            items, added = creator.repairer.repair(sampled)
            out.append(Surprise(items, sampled, tuple(added), attempts, dict(why)))
            attempts = 0
            why = dict.fromkeys(why, 0)
            if len(out) == target:
                break
        else:
            stalled = skip(b, pos, batch)
        batch = min(2 * batch, BATCH)
    if not out:
        raise BreakfastError(
            f"no new breakfast found in {drawn} samples: the {taught} leave too little to vary; "
            f"teach more, or try a larger --jitter (now {creator.sampler.jitter:g})" + skipped)
    if limited:
        out.note = f"only {reachable} new breakfast{'s are' if reachable != 1 else ' is'} reachable from this memory" + (
            f"; found {len(out)} of them ({drawn} samples, the last {max_attempts} without a new one)"
            if len(out) < reachable else "") + skipped
    elif len(out) < count:
        out.note = (f"found {len(out)} of {count} new breakfasts; the last {max_attempts} of {drawn} samples "
                    "brought nothing new (the rest are too unlikely under this memory)")
    return out
