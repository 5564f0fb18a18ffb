"""The study log: every interaction with the page, one JSON object a line, in the store.

    log = StudyLog(home, Session(participant="P01", condition="A", seed=0, robot="realistic", ...))
    log.start({...})                      # the session-start line
    ticket = log.ticket()                 # when a request arrives: its place in the log
    log.finish(ticket, "bring", inputs, outcome, time=arrived, page=2)
    log.close()                           # the session-end line (unfinished requests said so)

``<home>/gui_log.jsonl``; each line holds (docs/gui.md lists them for a study's analysis)

* ``time``: when the request arrived (UTC, ISO 8601 with milliseconds);
* ``finished``: when its outcome was known (a Bring with the robot: when the robot was done);
* ``seq``: the request's number in this session (1, 2, ...): lines are written in this order,
  the order the requests arrived, so a refused second Bring comes after the Bring it met;
* ``action``: teach | bring | surprise | surprise-bring | accept | reject | forget, or an
  event: session-start | session-end | page-load;
* ``inputs``: what the participant gave (the name, the items, the accepted name, ...);
* ``outcome``: ``{"ok": bool, "status": HTTP status}`` and either ``"error"`` (the one-line
  message the page showed) or what happened (the breakfast taught, the task plan's
  breakfast and day, per-object PE/ME/GE, the surprise's items, a replay's path, ...);
* the session's own fields on every line: ``participant``, ``session``, ``condition``,
  ``seed``, ``robot_seed``, ``robot``, ``household``, ``sim``, ``version``;
* ``page``: which page load sent the request (the number of its page-load line), when known.

A line is appended by rewriting the file atomically (temp file in the same directory, fsync,
os.replace) under its own lock, ``.gui_log.lock``: a cut-short write leaves the log as it
was, never half a line, and a robot run holding the store's lock never delays the log.
A request's line waits for every earlier request's line (a long Bring holds the lines behind
it in memory until the robot is done); ``close`` writes what is still waiting.
"""

from __future__ import annotations

import json
import threading
from dataclasses import asdict, dataclass
from datetime import datetime, timezone
from pathlib import Path

FILE = "gui_log.jsonl"
LOCK = ".gui_log.lock"
EVENTS = ("session-start", "session-end", "page-load")
STOPPED = {"ok": False, "status": 503, "error": "the server stopped before this request was answered"}


def now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


def session_id(participant: str | None) -> str:
    """Unique and sortable: the UTC start time, the participant, four random hex digits."""
    import secrets

    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return f"{stamp}-{participant + '-' if participant else ''}{secrets.token_hex(2)}"


@dataclass(frozen=True)
class Session:
    participant: str | None = None
    session: str | None = None
    condition: str | None = None
    seed: int | None = None
    robot_seed: int = 0
    robot: str = "realistic"
    household: str | None = None
    sim: bool = False
    version: str = ""

    def fields(self) -> dict:
        return asdict(self)


class StudyLog:
    def __init__(self, home: Path, session: Session | None = None):
        from breakfast_cli import __version__
        from breakfast_cli.memory.store import Store

        self.store = Store(home)  # its atomic writer only; no household hook, no store lock
        self.path = self.store.path(FILE)
        self.session = session or Session(session=session_id(None), version=__version__)
        self._lock = threading.Lock()
        self._next = 1  # the next ticket given out
        self._written = 0  # every ticket up to here is in the file
        self._ready: dict[int, dict] = {}  # finished lines waiting for an earlier one
        self._open: dict[int, dict] = {}  # tickets given out and not finished: {"time", "action"}

    # -- the session's own lines -------------------------------------------------------------------
    def start(self, inputs: dict | None = None) -> dict:
        return self.event("session-start", inputs or {})

    def event(self, action: str, inputs: dict | None = None, page: int | None = None) -> dict:
        t = self.ticket(action)
        return self.finish(t, action, inputs or {}, {"ok": True, "status": 200}, page=page)

    def close(self) -> None:
        """The session-end line, after a line for every request still unanswered (status 503)."""
        with self._lock:
            waiting = dict(self._open)
        for t, info in sorted(waiting.items()):
            self.finish(t, info["action"], {}, dict(STOPPED), time=info["time"])
        self.event("session-end")

    # -- a request's line ---------------------------------------------------------------------------
    def ticket(self, action: str = "") -> int:
        with self._lock:
            t = self._next
            self._next += 1
            self._open[t] = {"time": now(), "action": action}
            return t

    def finish(self, ticket: int, action: str, inputs: dict, outcome: dict, time: str | None = None,
               page: int | None = None) -> dict:
        with self._lock:
            info = self._open.pop(ticket, None)
            if info is None:  # already written (close() answered it for a request still running)
                return {}
            entry = {"time": time or info["time"], "finished": now(), "seq": ticket, "action": action,
                     "inputs": inputs, "outcome": outcome, **self.session.fields()}
            if page is not None:
                entry["page"] = page
            self._ready[ticket] = entry
            lines = []
            while self._written + 1 in self._ready:
                self._written += 1
                lines.append(self._ready.pop(self._written))
            if lines:
                self._append(lines)
            return entry

    def _append(self, entries: list[dict]) -> None:
        from filelock import FileLock

        text = "".join(json.dumps(e, sort_keys=False, default=str) + "\n" for e in entries)
        self.store._ensure_home()
        with FileLock(str(self.store.path(LOCK)), timeout=30):
            try:
                old = self.path.read_text(encoding="utf-8")
            except FileNotFoundError:
                old = ""
            if old and not old.endswith("\n"):
                old += "\n"
            self.store.write_text(FILE, old + text)

    def entries(self) -> list[dict]:
        try:
            text = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return []
        return [json.loads(line) for line in text.splitlines() if line.strip()]
