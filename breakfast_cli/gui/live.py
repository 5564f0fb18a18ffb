"""What the page sees live: events from the robot's worker thread to every open page.

    channel = Channel(); channel.bind(asyncio loop)      # the server's loop
    channel.publish("step", {"text": "pick milk"})       # from any thread
    async for text in channel.subscribe(): ...           # one SSE stream (server.py)

    view = LiveView(channel, items)                      # an episode observer (mind side):
    run_setup(items, ..., observers=[view])              # frames, step, progress; the room view
                                                         # and the table from the world's feed
    detect = tap_detections(detect, channel)             # the boxes the robot's detector found

Frames travel as JPEG, base64 in the event's JSON, stamped with the wall time the robot took
them (``taken``, Unix seconds) so the page (and bench/bench_gui.py) can tell the latency.
A page that cannot keep up loses its oldest events, never the newest; a page that connects
late gets the last event of each kind first.  Nothing here feeds back into the run.
"""

from __future__ import annotations

import asyncio
import json
import time

from breakfast_cli.recording.jpeg import jpeg_b64  # noqa: F401  (the page's pictures; gui/actions.py)

ROOM_EVERY_S = 0.5  # wall seconds between room views (each is a 320x240 render, world side)
QUEUE = 32  # events queued per page before old frames are dropped
KEPT = ("job", "frame", "detections", "room", "step", "progress", "table", "done", "state")  # replayed to a late page
STAYS = ("state",)  # replayed across jobs: the shared state is always current


class Channel:
    def __init__(self):
        self._loop: asyncio.AbstractEventLoop | None = None
        self._subs: set[asyncio.Queue] = set()
        self._last: dict[str, str] = {}
        self.published = 0

    def bind(self, loop: asyncio.AbstractEventLoop) -> None:
        self._loop = loop

    def publish(self, kind: str, data: dict) -> None:
        """Send an event to every page (thread-safe; never blocks the caller)."""
        text = f"event: {kind}\ndata: {json.dumps(data, separators=(',', ':'))}\n\n"
        self.published += 1
        loop = self._loop
        if loop is None or loop.is_closed():
            return
        try:
            loop.call_soon_threadsafe(self._fan_out, kind, text)
        except RuntimeError:  # the loop closed meanwhile (server shutting down)
            pass

    def reset(self) -> None:
        """A new job: what the last one showed is no longer replayed."""
        if self._loop is not None:
            self._loop.call_soon_threadsafe(self._forget_run)

    def _forget_run(self) -> None:
        for kind in [k for k in self._last if k not in STAYS]:
            del self._last[kind]

    def _fan_out(self, kind: str, text: str) -> None:
        if kind in KEPT:
            self._last.pop(kind, None)
            self._last[kind] = text  # replayed in the order last published: a late page ends where the others are
        for q in list(self._subs):
            if q.full():
                with _suppress():
                    q.get_nowait()  # the oldest goes: a slow page skips frames, not the end
            q.put_nowait(text)

    async def subscribe(self):
        q: asyncio.Queue = asyncio.Queue(QUEUE)
        for text in self._last.values():  # the run's last pictures first, the state (the job, the outcome) after
            q.put_nowait(text)
        self._subs.add(q)
        try:
            while True:
                try:
                    yield await asyncio.wait_for(q.get(), timeout=15)
                except asyncio.TimeoutError:
                    yield ": keep-alive\n\n"
        finally:
            self._subs.discard(q)


class _suppress:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return exc[0] is asyncio.QueueEmpty


def item_in(text: str, items) -> str | None:
    """The object a narration line is about ('pick milk' -> 'milk'; longest name first)."""
    words = text.replace(":", " ").split()
    for item in sorted(items, key=len, reverse=True):
        if item in words:
            return item
    return None


class LiveView:
    """An episode observer on the mind's side: the head frames the robot takes, its step and
    progress (from what it publishes), and the world's room feed handed on to the page.

    The room view and the dining table at the end are the world's to show (its room camera,
    its table): the world's driver renders them (world/room_feed.py, at most one room view per
    ``room_every`` wall seconds and within a small share of its CPU) and sends them over a
    second socket (``live`` asks for it; ``on_world_event`` passes each one on).  Everything
    here only watches: the run is the same with it or without it."""

    def __init__(self, channel: Channel, items, room_every: float = ROOM_EVERY_S):
        self.channel = channel
        self.items = list(items)
        self.live = {"room_every": float(room_every)}
        self.done: list[str] = []  # objects whose place (or hand-over) step has begun
        self.frames = 0
        self.room_views = 0
        self._sim_time = 0.0
        self._started = False
        self.cpu_spent = 0.0  # thread CPU seconds this view's own work took (the mind's side)

    # -- the observer interface (sessions/episode.py) -------------------------------------------------
    def _start(self) -> None:
        if not self._started:
            self._started = True
            self._progress(None, "starting")

    def on_world_event(self, kind: str, data: dict) -> None:
        """An event from the world's room feed (the room view, the table), to every page."""
        if kind == "room":
            self.room_views += 1
        self.channel.publish(kind, data)

    def on_frame(self, sim_time: float, frame) -> None:
        # every frame goes (the robot takes one per look, a few a second at most), so the
        # detections the tap sends next are always drawn over the frame they came from
        taken = time.time()
        c0 = time.thread_time()
        self._start()
        self._sim_time = float(sim_time)
        self.frames += 1
        h, w = frame.rgb.shape[:2]
        self.channel.publish("frame", {"jpeg": jpeg_b64(frame.rgb), "w": w, "h": h, "index": int(frame.index),
                                       "sim_time": round(float(sim_time), 2), "taken": taken})
        self.cpu_spent += time.thread_time() - c0

    def on_publish(self, sim_time: float, topic: str, data) -> None:
        if topic != "narration":
            return
        self._start()
        self._sim_time = float(sim_time)
        text = str(data.get("text", "")) if isinstance(data, dict) else str(data)
        item = item_in(text, self.items)
        if item and item not in self.done and (text.startswith("place ") or text.startswith("ask the user")):
            self.done.append(item)
        self.channel.publish("step", {"text": text, "sim_time": round(float(sim_time), 2)})
        self._progress(item, text)

    def finish(self):
        self.channel.publish("step", {"text": "done", "sim_time": round(self._sim_time, 2)})
        self._progress(None, "done", final=True)
        return None  # the run's JSON gets no key from the page

    def discard(self) -> None:
        self._progress(None, "stopped", final=True)

    # -- what the page is sent ----------------------------------------------------------------
    def _progress(self, item, text: str, final: bool = False) -> None:
        n = len(self.items)
        self.channel.publish("progress", {"done": n if final else len(self.done), "of": n, "object": item,
                                          "step": text})


def boxes_doc(dets, width: int, height: int) -> dict:
    return {"w": width, "h": height,
            "boxes": [{"label": d.label, "score": round(float(d.score), 3), "box": [int(v) for v in d.box]} for d in dets]}


def show_view(channel: Channel, rgb, dets, index: int) -> None:
    """One picture the robot looked at (while being taught) and its boxes, as a Bring's frames go."""
    now = time.time()
    h, w = rgb.shape[:2]
    channel.publish("frame", {"jpeg": jpeg_b64(rgb), "w": w, "h": h, "index": index, "taken": now})
    channel.publish("detections", {**boxes_doc(dets, w, h), "taken": now})


def tap_detections(detect, channel: Channel):
    """The robot's detector, unchanged, with a copy of each answer's boxes sent to the page."""

    def detect_and_show(rgb, depth, intrinsics, pose):
        dets = detect(rgb, depth, intrinsics, pose)
        channel.publish("detections", {**boxes_doc(dets, rgb.shape[1], rgb.shape[0]), "taken": time.time()})
        return dets

    return detect_and_show
