"""Video files of a run: which formats, checking a --video path, and the writers.

    check_video_file(Path("run.gif"))     # before any work: extension, writable, .mp4's extra
    sink = open_video(Path("run.gif"))    # sink.add(rgb HxWx3 uint8) ... sink.close() -> bytes written
    sink.discard()                        # a run that failed leaves no file behind

GIF is written with Pillow (already there through matplotlib); MP4 through imageio-ffmpeg,
which ships its own ffmpeg binary in its wheel: the optional extra ``breakfast-cli[video]``.
Both are imported here only, when a video is asked for, so ``breakfast --help`` stays light.
A file appears only when the run is done: frames go to a hidden partial file beside it, then
it is renamed into place.

Frames are taken every FRAME_INTERVAL simulated seconds and played at PLAYBACK_FPS, so a
video runs at PLAYBACK_FPS * FRAME_INTERVAL (5x) the robot's pace.
"""

from __future__ import annotations

from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

FORMATS = (".gif", ".mp4")
FRAME_INTERVAL = 0.5  # simulated seconds between frames
PLAYBACK_FPS = 10  # frames per second of playback: 5x the robot's pace
MP4_MISSING = ".mp4 videos need imageio-ffmpeg: pip install 'breakfast-cli[video]' (or use .gif)"


def video_format(path: Path, name: str = "--video") -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise BreakfastError(f"{name} {path}: unknown video format '{suffix or '(none)'}' "
                             f"(give a file ending in {' or '.join(FORMATS)})")
    return suffix


def require_mp4_writer():
    """imageio_ffmpeg, or the one-line error naming the extra."""
    try:
        import imageio_ffmpeg
    except ImportError:
        raise BreakfastError(MP4_MISSING) from None
    return imageio_ffmpeg


def check_video_file(path: Path, name: str = "--video") -> Path:
    """A video file we can write: a known extension, a writable place, .mp4's extra installed."""
    from breakfast_cli.base.outputs import check_output_file, check_path_names

    check_path_names(Path(path), name)  # a name over 255 bytes: one line, before any stat of it
    if Path(path).is_dir():
        check_output_file(Path(path), name)  # "is a directory; give a file name"
    fmt = video_format(path, name)
    check_output_file(Path(path), name)
    if fmt == ".mp4":
        require_mp4_writer()
    return Path(path)


def check_video_dir(path: Path, name: str = "--video") -> Path:
    """A directory for one video per setup (GIFs): it exists or can be created, and is writable."""
    from breakfast_cli.base.outputs import check_output_dir, check_path_names

    check_path_names(Path(path), name)
    if Path(path).suffix.lower() in FORMATS and not Path(path).is_dir():
        raise BreakfastError(f"{name} {path}: give a directory here (one video per setup goes into it), not a file")
    return check_output_dir(Path(path), name)


def _partial(path: Path) -> Path:
    """The hidden file a video is built in (base/outputs.py: beside the file a link names, or in
    the temporary directory for a device or FIFO); its real suffix last: ffmpeg picks its
    container from it."""
    from breakfast_cli.base.outputs import staging_path

    return staging_path(path)


class GifSink:
    """Frames quantised to a palette as they come (a quarter of an RGB frame's memory), saved at close."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.frames = []

    def add(self, rgb) -> None:
        from PIL import Image

        # one adaptive palette per frame (GIF's local colour tables): the inset and the room differ
        self.frames.append(Image.fromarray(rgb, "RGB").quantize(colors=255, method=Image.Quantize.FASTOCTREE))

    def close(self) -> int:
        if not self.frames:
            raise BreakfastError(f"--video {self.path}: no frames were recorded")
        from breakfast_cli.base.outputs import os_error, publish

        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = _partial(self.path)
        try:
            self.frames[0].save(tmp, format="GIF", save_all=True, append_images=self.frames[1:],
                                duration=round(1000 / PLAYBACK_FPS), loop=0, optimize=False)
        except BaseException as exc:  # a full disk: one line, and no partial video left
            tmp.unlink(missing_ok=True)
            if isinstance(exc, OSError):
                raise os_error(self.path, exc) from None
            raise
        self.frames = []
        return publish(tmp, self.path)

    def discard(self) -> None:
        self.frames = []


class Mp4Sink:
    """H.264 through imageio-ffmpeg's own ffmpeg, streamed: no frame is held in memory."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.tmp = None  # made with the first frame (a run that fails before it leaves nothing)
        self.writer = None
        self.size = None

    def add(self, rgb) -> None:
        if self.writer is None:
            imageio_ffmpeg = require_mp4_writer()
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.tmp = _partial(self.path)
            h, w = rgb.shape[:2]
            self.size = (w, h)
            self.writer = imageio_ffmpeg.write_frames(str(self.tmp), (w, h), fps=PLAYBACK_FPS, codec="libx264",
                                                      pix_fmt_out="yuv420p", macro_block_size=16, quality=6)
            self.writer.send(None)  # the generator starts ffmpeg
        self.writer.send(rgb.tobytes())

    def close(self) -> int:
        if self.writer is None:
            raise BreakfastError(f"--video {self.path}: no frames were recorded")
        from breakfast_cli.base.outputs import os_error, publish

        try:
            self.writer.close()
        except BaseException as exc:
            self.tmp.unlink(missing_ok=True)
            if isinstance(exc, OSError):
                raise os_error(self.path, exc) from None
            raise
        finally:
            self.writer = None
        return publish(self.tmp, self.path)

    def discard(self) -> None:
        if self.writer is not None:
            try:
                self.writer.close()
            finally:
                self.writer = None
        if self.tmp is not None:
            self.tmp.unlink(missing_ok=True)


def open_video(path: Path):
    """The writer for the path's format (checked again here: workers get paths, not options)."""
    fmt = video_format(path)
    return Mp4Sink(path) if fmt == ".mp4" else GifSink(path)
