"""A video of a run, recorded on the world's side: the room camera, the head view, the step.

    recorder = Recorder(open_video(path))                # breakfast_cli.recording.video's writers
    run_setup(..., observers=[recorder])                 # an observer (breakfast_cli.sessions.episode):
      recorder.attach(world, body)                       # a frame now and every 0.5 simulated s
      recorder.on_frame(t, frame)                        # the robot's latest head-camera frame
      recorder.on_publish(t, "narration", {"text"})      # what the robot is doing, as a caption
    info = recorder.finish()   # {"path", "format", "frames", "bytes"}; recorder.discard() on failure

Every frame is the fixed room camera (world/room_camera.py) at 320x240, with the robot's
latest head-camera frame as an inset (top left, over the wall: the tables stay in view) and the simulated time and current step as
a caption (bottom).  Everything flows one way, into the recorder: the body calls it from its
stepping, the Hardware hands it a copy of each frame the robot takes, the executor tells it
what step it is on; nothing it holds goes back.  Rendering steps no physics, so a recorded
run ends exactly as an unrecorded one (tests/test_video.py).

A recorder that fails (a full disk, a broken ffmpeg pipe) stops recording and keeps the
error; the run goes on untouched and ``finish()`` raises it afterwards.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording.video import FRAME_INTERVAL

INSET = (96, 72)  # the head view's inset, w x h (the head camera's 4:3)
INSET_MARGIN = 4
CAPTION_H = 16  # the caption bar's height in pixels
BORDER = (255, 255, 255)
NO_VIEW = (40, 40, 40)  # the inset before the robot has taken a frame


def _font():
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=11)  # Pillow >= 10.1 with FreeType: a scalable font
    except TypeError:
        return ImageFont.load_default()


def inset_box(width: int) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of the inset's picture (inside its one-pixel border), top left."""
    x0 = y0 = INSET_MARGIN + 1
    return x0, y0, x0 + INSET[0], y0 + INSET[1]


def shrink_view(rgb) -> np.ndarray:
    """A head-camera frame (any size) shrunk to the inset (area-averaged)."""
    from PIL import Image

    return np.asarray(Image.fromarray(np.ascontiguousarray(rgb, dtype=np.uint8), "RGB").resize(INSET, Image.BOX))


def compose(room, head_small, text: str, font=None) -> np.ndarray:
    """One video frame: the room view, the head view inset (or an empty box), the caption."""
    from PIL import Image, ImageDraw

    out = np.array(room, dtype=np.uint8, copy=True)
    h, w = out.shape[:2]
    x0, y0, x1, y1 = inset_box(w)
    out[y0 - 1:y1 + 1, x0 - 1:x1 + 1] = BORDER
    out[y0:y1, x0:x1] = NO_VIEW if head_small is None else head_small
    bar = out[h - CAPTION_H:]
    bar[:] = (bar.astype(np.uint16) * 2 // 7).astype(np.uint8)  # darkened: white text stays readable
    img = Image.fromarray(out, "RGB")
    ImageDraw.Draw(img).text((4, h - CAPTION_H + 2), text, fill=(255, 255, 255), font=font or _font())
    return np.asarray(img)


class Recorder:
    def __init__(self, sink, interval: float = FRAME_INTERVAL):
        self.sink = sink
        self.interval = float(interval)
        self.frames = 0
        self.error: Exception | None = None
        self.captions: list[tuple[float, str]] = []  # (simulated s, caption): what the video says when
        self._caption = "starting"
        self._head = None
        self._body = None
        self._camera = None
        self._font = None

    # -- what flows in -----------------------------------------------------------------------
    def head_view(self, rgb) -> None:
        """The Hardware hands over each frame the robot takes; a shrunk copy is kept."""
        if self.error is None:
            try:
                self._head = shrink_view(rgb)
            except Exception as exc:  # noqa: BLE001 - a recorder's fault must not reach the robot
                self._stop(exc)

    def caption(self, text: str) -> None:
        """The executor's current step ("navigate to kitchen-1", "pick milk")."""
        self._caption = str(text)
        t = self._body.sim_time if self._body is not None else 0.0
        self.captions.append((round(t, 3), self._caption))

    # -- as an observer (breakfast_cli.sessions.episode) ------------------------------------------------
    def attach(self, world, body) -> None:
        self.attach_to(world.client, world.scene, body)

    def on_frame(self, sim_time: float, frame) -> None:
        self.head_view(frame.rgb)

    def on_publish(self, sim_time: float, topic: str, data) -> None:
        if topic == "narration":
            self.caption(data["text"])

    # -- recording ---------------------------------------------------------------------------
    def attach_to(self, client_id: int, scene, body) -> None:
        """Fix the room camera on this scene, take the first frame, then one every interval."""
        from breakfast_cli.world.room_camera import room_camera

        self._client = client_id
        self._camera = room_camera(scene)
        self._body = body
        self._font = _font()
        self._frame(body.sim_time)
        body.every(self.interval, self._frame)

    def _frame(self, t: float) -> None:
        if self.error is not None:
            return
        try:
            from breakfast_cli.world.room_camera import render_room

            room = render_room(self._client, *self._camera)
            self.sink.add(compose(room, self._head, f"{t:6.1f} s  {self._caption}", self._font))
            self.frames += 1
        except Exception as exc:  # noqa: BLE001 - kept and raised by finish(), after the run
            self._stop(exc)

    def _stop(self, exc: Exception) -> None:
        self.error = exc
        if self._body is not None:
            self._body.every(None, None)

    def _detach(self) -> None:
        if self._body is not None and self.error is None:
            self._body.every(None, None)

    def finish(self) -> dict:
        """The last frame (the table as the robot left it), then the file; its facts for the JSON."""
        if self._body is not None and self.error is None:
            self._caption = "done"
            self._frame(self._body.sim_time)
        self._detach()
        path = Path(self.sink.path)
        if self.error is not None:
            self.sink.discard()
            raise BreakfastError(f"--video {path}: recording failed ({type(self.error).__name__}: {self.error})")
        try:
            size = self.sink.close()
        except OSError as exc:
            self.sink.discard()
            raise BreakfastError(f"--video {path}: cannot write it ({exc.strerror or exc})") from None
        return {"path": str(path), "format": path.suffix.lower().lstrip("."), "frames": self.frames, "bytes": size}

    def discard(self) -> None:
        self._detach()
        self.sink.discard()
