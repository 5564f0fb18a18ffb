"""The one state every open page shows, pushed to all of them as a ``state`` event.

    board = Board()
    board.told(seq, "bring", inputs, 200, doc)     # an action's outcome (any tab's)
    channel.publish("state", board.snapshot(job, memory, stm, surprise))

A snapshot holds the last action's outcome (the message line of every tab is drawn from
it), the last robot run's outcome (the result panel: a Bring's objects or plan), the current
job with the STM's choice once it is made, and what the store holds now: memory, the recent
days, the pending surprise.  A page opened mid-run or after a run draws itself from the last
snapshot (the channel replays it first), so every tab tells the same story.
"""

from __future__ import annotations

RUNS = ("bring", "surprise-bring")  # actions whose outcome fills the result panel


def slim(action: str, doc: dict) -> dict:
    """What a page needs of an outcome: a taught breakfast keeps one of the views it was seen in."""
    if action == "teach" and doc.get("views"):
        views = doc["views"]
        return {**doc, "views": [views[len(views) // 2]]}
    return doc


class Board:
    def __init__(self):
        self.seq = 0  # the last outcome told
        self.last: dict | None = None  # {seq, action, inputs, status, doc}
        self.last_run: dict | None = None
        self.last_surprise: dict | None = None  # the last proposal's doc (with its explanation)

    def told(self, seq: int, action: str, inputs: dict, status: int, doc: dict) -> dict:
        told = {"seq": seq, "action": action, "inputs": inputs, "status": status, "doc": slim(action, doc)}
        if status == 409:  # "the robot is busy" is news for the page that asked only
            return told
        if seq >= self.seq:
            self.seq, self.last = seq, told
        if action in RUNS and status == 200:
            self.last_run = told
        if action == "surprise" and status == 200:
            self.last_surprise = doc
        return told

    def snapshot(self, job: dict | None, memory: dict, stm: dict, pending: dict, jobs: int = 0) -> dict:
        """``jobs``: how many jobs were claimed so far (a page that saw a newer one keeps it)."""
        surprise = None
        if pending.get("pending"):
            items = pending["pending"][0]["items"]
            known = self.last_surprise if self.last_surprise and self.last_surprise.get("items") == items else None
            surprise = known or {"items": items, "story": [], "explain": []}
        return {"seq": self.seq, "jobs": jobs, "job": job, "last": self.last, "last_run": self.last_run,
                "memory": memory, "stm": stm, "surprise": surprise}
