"""The study log: every interaction with the page, one JSON object a line, in the store.

``<home>/gui_log.jsonl``; each line holds

* ``time``: when the request arrived (UTC, ISO 8601 with milliseconds);
* ``finished``: when its outcome was known (a Bring with the robot: when the robot was done);
* ``action``: teach | bring | surprise | surprise-bring | accept | reject | forget;
* ``inputs``: what the participant gave (the name, the items, the accepted name, ...);
* ``outcome``: ``{"ok": bool, "status": HTTP status}`` and either ``"error"`` (the one-line
  message the page showed) or what happened (the breakfast taught, the task plan's
  breakfast and day, per-object PE/ME/GE, the surprise's items, ...).

A line is appended by rewriting the file atomically (temp file in the same directory, fsync,
os.replace) under its own lock, ``.gui_log.lock``: a cut-short write leaves the log as it
was, never half a line, and a robot run holding the store's lock never delays the log.
"""

from __future__ import annotations

import json
from datetime import datetime, timezone
from pathlib import Path

FILE = "gui_log.jsonl"
LOCK = ".gui_log.lock"


def now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


class StudyLog:
    def __init__(self, home: Path):
        from breakfast_cli.memory.store import Store

        self.store = Store(home)  # its atomic writer only; no household hook, no store lock
        self.path = self.store.path(FILE)

    def append(self, action: str, inputs: dict, outcome: dict, time: str | None = None) -> dict:
        from filelock import FileLock

        entry = {"time": time or now(), "finished": now(), "action": action, "inputs": inputs, "outcome": outcome}
        line = json.dumps(entry, sort_keys=False, default=str) + "\n"
        self.store._ensure_home()
        with FileLock(str(self.store.path(LOCK)), timeout=30):
            try:
                old = self.path.read_text(encoding="utf-8")
            except FileNotFoundError:
                old = ""
            if old and not old.endswith("\n"):
                old += "\n"
            self.store.write_text(FILE, old + line)
        return entry

    def entries(self) -> list[dict]:
        try:
            text = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return []
        return [json.loads(line) for line in text.splitlines() if line.strip()]
