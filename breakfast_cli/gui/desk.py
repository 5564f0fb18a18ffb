"""One robot at a time: the simulated robot's jobs run here, one after another, never two.

    desk = Desk(channel)
    job = desk.claim("bring", inputs)     # raises Busy (HTTP 409) while another job runs
    doc = await desk.run(job, fn)         # fn() runs in a worker thread; the page sees "job" events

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


class Desk:
    def __init__(self, channel):
        self.channel = channel
        self._lock = threading.Lock()
        self._current: Job | None = None
        self._count = 0

    @property
    def current(self) -> Job | None:
        return self._current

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

    async def run(self, job: Job, fn):
        """Run fn() in a worker thread for this claimed job; the claim is released after."""
        import anyio

        self.channel.reset()
        self.channel.publish("job", {"id": job.id, "action": job.action, "inputs": job.inputs, "state": "running"})
        state = "failed"
        try:
            doc = await anyio.to_thread.run_sync(fn)
            state = "done"
            return doc
        finally:
            self.release(job)
            self.channel.publish("job", {"id": job.id, "action": job.action, "inputs": job.inputs, "state": state})
