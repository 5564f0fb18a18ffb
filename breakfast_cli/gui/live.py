"""What the page sees live: events from the robot's worker thread to every open page.

    channel = Channel(); channel.bind(asyncio loop)      # the server's loop
    channel.publish("step", {"text": "pick milk"})       # from any thread
    async for text in channel.subscribe(): ...           # one SSE stream (server.py)

    view = LiveView(channel, items)                      # an episode observer (world side):
    run_setup(items, ..., observers=[view])              # frames, room view, step, progress
    detect = tap_detections(detect, channel)             # the boxes the robot's detector found

Frames travel as JPEG, base64 in the event's JSON, stamped with the wall time the robot took
them (``taken``, Unix seconds) so the page (and bench/bench_gui.py) can tell the latency.
A page that cannot keep up loses its oldest events, never the newest; a page that connects
late gets the last event of each kind first.  Nothing here feeds back into the run.
"""

from __future__ import annotations

import asyncio
import base64
import json
import time

ROOM_EVERY_S = 0.5  # wall seconds between room views (each is a 320x240 render)
ROOM_TICK_S = 0.1  # simulated seconds between looks at the wall clock (the body's timer)
ROOM_CPU_SHARE = 0.05  # the room view waits while the page's work has cost more than this share of the run's CPU
QUEUE = 32  # events queued per page before old frames are dropped
KEPT = ("job", "frame", "detections", "room", "step", "progress", "table", "done", "state")  # replayed to a late page
STAYS = ("state",)  # replayed across jobs: the shared state is always current


def jpeg_b64(rgb, quality: int = 75) -> str:
    import cv2

    ok, buf = cv2.imencode(".jpg", rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return base64.b64encode(buf.tobytes()).decode("ascii")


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
    """An episode observer on the world's side: head frames, room view, step and progress.

    The room view is rendered from the body's timer: every ROOM_TICK_S simulated seconds it
    looks at the clocks, and renders at most once per ``room_every`` wall seconds and only
    while everything this view has done so far cost under ROOM_CPU_SHARE of the process's CPU
    since the run began.  On a loaded machine, where a run's wall time stretches, the room
    view slows down with it instead of taking a larger share of the CPU."""

    def __init__(self, channel: Channel, items, room_every: float = ROOM_EVERY_S):
        self.channel = channel
        self.items = list(items)
        self.room_every = room_every
        self.done: list[str] = []  # objects whose place (or hand-over) step has begun
        self.frames = 0
        self._world = None
        self._body = None
        self._camera = None
        self._last_room = 0.0
        self.cpu_spent = 0.0  # thread CPU seconds this view's own work took
        self._cpu0 = 0.0

    # -- the observer interface (sessions/episode.py) -------------------------------------------------
    def attach(self, world, body) -> None:
        from breakfast_cli.world.room_camera import room_camera

        self._cpu0 = time.process_time()
        c0 = time.thread_time()
        self._world, self._body = world, body
        self._camera = room_camera(world.scene)
        self._progress(None, "starting")
        self._room(0.0)
        body.every(ROOM_TICK_S, self._tick)  # the body's one timer: a GUI run records no video
        self.cpu_spent += time.thread_time() - c0

    def _tick(self, sim_time: float) -> None:
        if time.monotonic() - self._last_room < self.room_every:
            return
        if self.cpu_spent > ROOM_CPU_SHARE * (time.process_time() - self._cpu0):
            return
        c0 = time.thread_time()
        self._room(sim_time)
        self.cpu_spent += time.thread_time() - c0

    def on_frame(self, sim_time: float, frame) -> None:
        # every frame goes (the robot takes one per look, a few a second at most), so the
        # detections the tap sends next are always drawn over the frame they came from
        taken = time.time()
        c0 = time.thread_time()
        self.frames += 1
        h, w = frame.rgb.shape[:2]
        self.channel.publish("frame", {"jpeg": jpeg_b64(frame.rgb), "w": w, "h": h, "index": int(frame.index),
                                       "sim_time": round(float(sim_time), 2), "taken": taken})
        self.cpu_spent += time.thread_time() - c0

    def on_publish(self, sim_time: float, topic: str, data) -> None:
        if topic != "narration":
            return
        text = str(data.get("text", "")) if isinstance(data, dict) else str(data)
        item = item_in(text, self.items)
        if item and item not in self.done and (text.startswith("place ") or text.startswith("ask the user")):
            self.done.append(item)
        self.channel.publish("step", {"text": text, "sim_time": round(float(sim_time), 2)})
        self._progress(item, text)

    def finish(self):
        self._body.every(None, None)
        self.channel.publish("step", {"text": "done", "sim_time": round(float(self._body.sim_time), 2)})
        self._progress(None, "done", final=True)
        self._room(None)
        self.channel.publish("table", {"jpeg": jpeg_b64(dining_picture(self._world))})
        return None  # the run's JSON gets no key from the page

    def discard(self) -> None:
        if self._body is not None:
            self._body.every(None, None)
        self._progress(None, "stopped", final=True)

    # -- what the page is sent ----------------------------------------------------------------
    def _progress(self, item, text: str, final: bool = False) -> None:
        n = len(self.items)
        self.channel.publish("progress", {"done": n if final else len(self.done), "of": n, "object": item,
                                          "step": text})

    def _room(self, sim_time) -> None:
        from breakfast_cli.world.room_camera import render_room

        self._last_room = time.monotonic()
        rgb = render_room(self._world.client, *self._camera)
        self.channel.publish("room", {"jpeg": jpeg_b64(rgb, 70), "sim_time": sim_time})


def dining_picture(world):
    """The dining table as the robot left it (the world's own --captures view)."""
    import tempfile
    from pathlib import Path

    import cv2

    with tempfile.TemporaryDirectory(prefix="breakfast-gui-") as tmp:
        path = Path(tmp) / "dining.bmp"  # uncompressed: the round trip through a file costs nothing
        world.capture_dining(path)
        return cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)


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
