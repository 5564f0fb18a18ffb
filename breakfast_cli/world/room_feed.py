"""What only the world can show a page: the room camera's view and the dining table at the end,
sent as events to the mind's process (the GUI's live view, gui/live.py, publishes them).

    feed = RoomFeed(send, room_every=0.5)    # send(kind, data): one event over the driver's
    feed.attach(world, body)                 #   second socket (world/process.py)
    feed.finish(); feed.discard()

The room view is rendered from the body's timer: every ROOM_TICK_S simulated seconds it looks
at the clocks, and renders at most once per ``room_every`` wall seconds and only while what
this feed has done so far cost under ROOM_CPU_SHARE of this process's CPU since the run began.
On a loaded machine, where a run's wall time stretches, the room view slows down with it
instead of taking a larger share of the CPU.  Nothing here feeds back into the run.
"""

from __future__ import annotations

import time

ROOM_TICK_S = 0.1  # simulated seconds between looks at the wall clock (the body's timer)
ROOM_CPU_SHARE = 0.05  # the room view waits while the feed has cost more than this share of the CPU


class RoomFeed:
    def __init__(self, send, room_every: float):
        self._send = send
        self.room_every = float(room_every)
        self._world = self._body = self._camera = None
        self._last_room = 0.0
        self.cpu_spent = 0.0
        self._cpu0 = 0.0

    def attach(self, world, body) -> None:
        from breakfast_cli.world.room_camera import room_camera

        self._cpu0 = time.process_time()
        c0 = time.thread_time()
        self._world, self._body = world, body
        self._camera = room_camera(world.scene)
        self._room(0.0)
        body.every(ROOM_TICK_S, self._tick, key="room-feed")
        self.cpu_spent += time.thread_time() - c0

    def _tick(self, sim_time: float) -> None:
        if time.monotonic() - self._last_room < self.room_every:
            return
        if self.cpu_spent > ROOM_CPU_SHARE * (time.process_time() - self._cpu0):
            return
        c0 = time.thread_time()
        self._room(sim_time)
        self.cpu_spent += time.thread_time() - c0

    def _room(self, sim_time) -> None:
        from breakfast_cli.recording.jpeg import jpeg_b64
        from breakfast_cli.world.room_camera import render_room

        self._last_room = time.monotonic()
        rgb = render_room(self._world.client, *self._camera)
        self._send("room", {"jpeg": jpeg_b64(rgb, 70), "sim_time": sim_time})

    def finish(self):
        from breakfast_cli.recording.jpeg import jpeg_b64

        self._body.every(None, None, key="room-feed")
        self._room(None)
        self._send("table", {"jpeg": jpeg_b64(dining_picture(self._world))})
        return None

    def discard(self) -> None:
        if self._body is not None:
            self._body.every(None, None, key="room-feed")


def dining_picture(world):
    """The dining table as the robot left it (the world's own --captures view)."""
    import tempfile
    from pathlib import Path

    import cv2

    with tempfile.TemporaryDirectory(prefix="breakfast-gui-") as tmp:
        path = Path(tmp) / "dining.bmp"  # uncompressed: the round trip through a file costs nothing
        world.capture_dining(path)
        return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)
