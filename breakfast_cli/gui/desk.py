"""One robot at a time: the simulated robot's jobs run here, one after another, never two.

    desk = Desk(channel)
    job = desk.claim("bring", inputs)     # raises Busy (HTTP 409) while another job runs
    doc = await desk.run(job, fn)         # fn() runs in a worker thread; every page sees "job" events
    desk.announce(job, name, items, why)  # from the run: the STM's choice, named to every page

The claim is taken before any simulation is built, so a second Teach or Bring is refused at
once; it is given back when the job ends however it ends.  The store's own lock (the CLI's)
is taken inside the job by the library calls, as `breakfast serve --sim` takes it.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

from breakfast_cli.base.errors import BreakfastError


class Busy(BreakfastError):
    """The robot is working on another job (HTTP 409)."""


@dataclass
class Job:
    id: int
    action: str
    inputs: dict
    started: float = field(default_factory=time.time)
    chosen: dict | None = None  # {"breakfast", "items", "reason"} once the choice is made
    state: str = "running"

    def to_json(self) -> dict:
        return {"id": self.id, "action": self.action, "inputs": self.inputs, "state": self.state,
                "chosen": self.chosen}


class Desk:
    def __init__(self, channel):
        self.channel = channel
        self._lock = threading.Lock()
        self._current: Job | None = None
        self._count = 0

    @property
    def current(self) -> Job | None:
        return self._current

    @property
    def claimed(self) -> int:
        """How many jobs were claimed so far (the newest job's id)."""
        return self._count

    def claim(self, action: str, inputs: dict) -> Job:
        with self._lock:
            if self._current is not None:
                what = self._current.action
                name = self._current.inputs.get("name")
                raise Busy(f"the robot is busy ({what}{f' {name!r}' if name else ''}); try again when it is done")
            self._count += 1
            self._current = Job(self._count, action, inputs)
            return self._current

    def release(self, job: Job) -> None:
        with self._lock:
            if self._current is job:
                self._current = None

    def announce(self, job: Job, breakfast: str, items, reason: str) -> None:
        """The run's choice (a least-eaten Bring's breakfast), told to every page as it starts."""
        job.chosen = {"breakfast": breakfast, "items": list(items), "reason": reason}
        self.channel.publish("job", job.to_json())

    async def run(self, job: Job, fn, robot: bool = True):
        """Run fn() in a worker thread for this claimed job; the claim is released after.
        ``robot``: the robot's camera will show this job (the last run's pictures are not replayed)."""
        import anyio

        if robot:
            self.channel.reset()
        self.channel.publish("job", job.to_json())
        ended = "failed"
        try:
            doc = await anyio.to_thread.run_sync(fn)
            ended = "done"
            return doc
        finally:
            job.state = ended
            self.release(job)
            self.channel.publish("job", job.to_json())
