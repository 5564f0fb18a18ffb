"""The user's answer to a surprise: the pending proposal, accepted ones, rejected sets.

``surprises.json`` in the home holds

* ``pending``: what the last ``breakfast surprise`` proposed (one entry per surprise
  of ``--count N``, numbered from 1), each with the STM day on which the robot set it
  up (``surprise --sim``) or null;
* ``rejected``: item sets the user refused; ``surprise`` never proposes them again;
* ``last``: the last answer (so "accept" twice can say what happened the first time).

Accepting teaches the set into episodic memory with ``origin: surprise`` and, when
the robot had set it up, renames that STM day from "surprise" to the new name (the
user ate it: the least-eaten count must know).  Every change happens under the
store's lock and every file is replaced atomically; memory.yaml and stm.json are
written before surprises.json, so an accept cut short leaves the proposal pending
and trying again reports the breakfast as already taught rather than losing it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timezone

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.yamlio import SCHEMA_VERSION, check_keys, check_schema
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.memory import episodic, stm
from breakfast_cli.memory.store import Store

FILE = "surprises.json"
DEFAULT_PREFIX = "surprise"


def _now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


@dataclass
class Proposal:
    n: int  # its number in the last `surprise` run (1 with a single surprise)
    items: tuple[str, ...]
    day: int | None = None  # the STM day the robot set it up (surprise --sim)
    at: str = ""

    def to_json(self) -> dict:
        return {"n": self.n, "items": list(self.items), "day": self.day, "at": self.at}


@dataclass
class SurpriseLog:
    pending: list[Proposal] = field(default_factory=list)
    rejected: list[dict] = field(default_factory=list)  # {"items": [...], "at": str}
    last: dict | None = None  # {"verdict": accepted | rejected, "items", "name"?, "at"}

    def rejected_sets(self) -> list[tuple[str, ...]]:
        return [tuple(r["items"]) for r in self.rejected]


def _items(value, where: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or not all(isinstance(i, str) for i in value):
        raise BreakfastError(f"{where}: 'items' must be a non-empty list of object names")
    return tuple(value)


def parse_log(doc, source: str) -> SurpriseLog:
    if doc is None:
        return SurpriseLog()
    check_schema(doc, source, "pending and rejected surprises")
    check_keys(doc, source, ("schema_version", "pending", "rejected", "last"))
    pending, rejected = doc.get("pending", []), doc.get("rejected", [])
    if not isinstance(pending, list) or not isinstance(rejected, list):
        raise BreakfastError(f"{source}: 'pending' and 'rejected' must be lists")
    log = SurpriseLog()
    for i, p in enumerate(pending):
        where = f"{source}: pending surprise {i + 1}"
        if not isinstance(p, dict):
            raise BreakfastError(f"{where}: must be an object")
        n, day = p.get("n", i + 1), p.get("day")
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise BreakfastError(f"{where}: 'n' must be a positive integer")
        if day is not None and (isinstance(day, bool) or not isinstance(day, int) or day < 1):
            raise BreakfastError(f"{where}: 'day' must be a positive integer or null")
        log.pending.append(Proposal(n, _items(p.get("items"), where), day, str(p.get("at", ""))))
    for i, r in enumerate(rejected):
        where = f"{source}: rejected set {i + 1}"
        if not isinstance(r, dict):
            raise BreakfastError(f"{where}: must be an object")
        log.rejected.append({"items": list(_items(r.get("items"), where)), "at": str(r.get("at", ""))})
    last = doc.get("last")  # only ever quoted in messages: anything unexpected is dropped
    ok = (isinstance(last, dict) and last.get("verdict") in ("accepted", "rejected")
          and isinstance(last.get("items"), list) and all(isinstance(i, str) for i in last["items"]))
    log.last = last if ok else None
    return log


def load(store: Store) -> SurpriseLog:
    return parse_log(store.read_json(FILE), str(store.path(FILE)))


def save(store: Store, log: SurpriseLog) -> None:
    store.write_json(
        FILE,
        {
            "schema_version": SCHEMA_VERSION,
            "pending": [p.to_json() for p in log.pending],
            "rejected": log.rejected,
            "last": log.last,
        },
    )


def rejected_for(store: Store, catalog: Catalog) -> list[tuple[str, ...]]:
    """The rejected sets that this catalog can still express (an item gone from a custom
    catalog can never be proposed anyway)."""
    return [s for s in load(store).rejected_sets() if all(i in catalog for i in s)]


def propose(store: Store, proposals: list[tuple[tuple[str, ...], int | None]]) -> None:
    """Remember what `surprise` just proposed (replacing an older, unanswered proposal)."""
    with store.locked():
        log = load(store)
        now = _now()
        log.pending = [Proposal(i, tuple(items), day, now) for i, (items, day) in enumerate(proposals, 1)]
        save(store, log)


def _take(log: SurpriseLog, which: int | None, verb: str) -> Proposal:
    """The pending proposal to answer (``which``: its number, needed when several are pending)."""
    if not log.pending:
        last = log.last or {}
        if last.get("verdict") == "accepted":
            why = f": the last surprise ({', '.join(last.get('items', []))}) was already accepted as '{last.get('name')}'"
        elif last.get("verdict") == "rejected":
            why = f": the last surprise ({', '.join(last.get('items', []))}) was already rejected"
        else:
            why = ""
        raise BreakfastError(f"no surprise is pending to {verb}{why}; run `breakfast surprise` first")
    numbers = [p.n for p in log.pending]
    if which is None:
        if len(log.pending) > 1:
            raise BreakfastError(f"{len(log.pending)} surprises are pending ({', '.join(map(str, numbers))}): say which with --which N")
        return log.pending[0]
    for p in log.pending:
        if p.n == which:
            return p
    raise BreakfastError(f"no pending surprise number {which} (pending: {', '.join(map(str, numbers))})")


def default_name(memory) -> str:
    taken = {b.name for b in memory}
    i = 1
    while f"{DEFAULT_PREFIX}-{i}" in taken:
        i += 1
    return f"{DEFAULT_PREFIX}-{i}"


def accept(store: Store, catalog: Catalog, name: str | None = None, which: int | None = None) -> tuple[episodic.Breakfast, int | None]:
    """Teach the pending surprise as a breakfast of origin 'surprise'.  Returns it and the STM
    day renamed after it (None when the robot had not set it up)."""
    if name is not None:
        episodic.check_name(name)
    with store.locked():
        log = load(store)
        p = _take(log, which, "accept")
        memory = episodic.load(store, catalog)
        name = name if name is not None else default_name(memory)
        if any(b.name == name for b in memory):
            raise BreakfastError(f"'{name}' is already taught: choose another --name")
        b = episodic.make_breakfast(name, p.items, catalog, source="surprise", origin="surprise")
        episodic.teach(store, catalog, [b])
        renamed = _name_the_day(store, p, name) if p.day is not None else None
        log.pending.remove(p)
        log.last = {"verdict": "accepted", "items": list(b.items), "name": name, "at": _now()}
        save(store, log)
    return b, renamed


def _name_the_day(store: Store, p: Proposal, name: str) -> int | None:
    """The day the robot set the surprise up now bears its name (if the log still has it)."""
    short = stm.load(store)
    for i, d in enumerate(short.days):
        if d.day == p.day and d.reason == "surprise" and tuple(d.items) == p.items:
            short.days[i] = stm.Day(d.day, name, d.items, d.reason, d.at, d.correct)
            stm.save(store, short)
            return d.day
    return None


def reject(store: Store, catalog: Catalog, which: int | None = None) -> tuple[str, ...]:
    """Refuse the pending surprise: it is never proposed again."""
    with store.locked():
        log = load(store)
        p = _take(log, which, "reject")
        items = catalog.canonical(p.items) if all(i in catalog for i in p.items) else p.items
        if items not in log.rejected_sets():
            log.rejected.append({"items": list(items), "at": _now()})
        log.pending.remove(p)
        log.last = {"verdict": "rejected", "items": list(items), "at": _now()}
        save(store, log)
    return items


def forget_rejected(store: Store, catalog: Catalog, which: str) -> tuple[str, ...]:
    """Drop one rejected set (by its number in `memory rejected`, or by its items) so that
    surprise may propose it again."""
    with store.locked():
        log = load(store)
        sets = log.rejected_sets()
        if not sets:
            raise BreakfastError("no rejected surprises to forget")
        if which.strip().isdigit():
            i = int(which)
            if not 1 <= i <= len(sets):
                raise BreakfastError(f"no rejected set number {i} (there are {len(sets)})")
            index = i - 1
        else:
            wanted = catalog.canonical([p.strip() for p in which.split(",")])
            if wanted not in sets:
                raise BreakfastError(f"{', '.join(wanted)} is not a rejected set (`breakfast memory rejected` lists them)")
            index = sets.index(wanted)
        gone = sets[index]
        del log.rejected[index]
        save(store, log)
    return gone


RULES_FROM = ("taught", "all")


def check_rules_from(value: str) -> str:
    if value not in RULES_FROM:
        raise BreakfastError(f"--rules-from must be one of {', '.join(RULES_FROM)} (got '{value}')")
    return value


def rules_memory(memory, rules_from: str):
    """The breakfasts the is_required rules are learned from: those the user taught (the
    paper's way, the default) or all of memory, accepted surprises too."""
    return list(memory) if check_rules_from(rules_from) == "all" else [b for b in memory if b.origin == "taught"]
