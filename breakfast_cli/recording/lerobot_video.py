"""The dataset's mp4s with PyAV: one episode's head camera streamed into a file as it is sampled,
and episodes joined into a dataset's video file packet by packet (no second encoding).

    enc = EpisodeVideo(Path("head.mp4"), depth=False)   # or depth=True: 12-bit grey HEVC
    enc.add(rgb)   /   enc.add(depth_mm)                 # one frame per dataset row, at FPS
    n = enc.close()
    seconds = concatenate([old.mp4, new.mp4], Path("joined.mp4"))  # from_timestamp of each part

LeRobot joins episodes into one file the same way (lerobot/datasets/video_utils.py
``concatenate_video_files``: remuxing, each part's timestamps shifted by the duration before
it); its readers then find an episode's frames at from_timestamp + frame_index / fps.
Depth is quantized as lerobot/datasets/depth_utils.py ``quantize_depth`` does (logarithmic,
12-bit codes between DEPTH_MIN_M and DEPTH_MAX_M with DEPTH_SHIFT_M) so its
``dequantize_depth`` gives millimetres back; a reading of 0 (no return) becomes the lowest code.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np

from breakfast_cli.recording import lerobot_format as fmt


def quantize_depth_mm(depth_mm: np.ndarray) -> np.ndarray:
    """uint16 millimetres -> uint16 12-bit codes (LeRobot's logarithmic quantization)."""
    d = np.asarray(depth_mm, dtype=np.float32)
    lo = math.log(fmt.DEPTH_MIN_M * 1000.0 + fmt.DEPTH_SHIFT_M * 1000.0)
    hi = math.log(fmt.DEPTH_MAX_M * 1000.0 + fmt.DEPTH_SHIFT_M * 1000.0)
    norm = (np.log(d + np.float32(fmt.DEPTH_SHIFT_M * 1000.0)) - lo) / (hi - lo)
    return np.rint(norm * fmt.DEPTH_QMAX).clip(0, fmt.DEPTH_QMAX).astype(np.uint16)


def dequantize_depth_mm(codes: np.ndarray) -> np.ndarray:
    """12-bit codes -> float32 millimetres (the inverse, for tests and readers without LeRobot)."""
    lo = math.log(fmt.DEPTH_MIN_M * 1000.0 + fmt.DEPTH_SHIFT_M * 1000.0)
    hi = math.log(fmt.DEPTH_MAX_M * 1000.0 + fmt.DEPTH_SHIFT_M * 1000.0)
    norm = np.asarray(codes, dtype=np.float64) / fmt.DEPTH_QMAX
    return (np.exp(lo + norm * (hi - lo)) - fmt.DEPTH_SHIFT_M * 1000.0).astype(np.float32)


class EpisodeVideo:
    """One episode's video of one key, encoded frame by frame (the frames never pile up in memory)."""

    def __init__(self, path: Path, depth: bool):
        import av

        self.path = Path(path)
        self.depth = depth
        self.frames = 0
        self._container = av.open(str(self.path), "w", format="mp4")
        codec, pix_fmt, options = ((fmt.DEPTH_CODEC, fmt.DEPTH_PIX_FMT, fmt.DEPTH_OPTIONS) if depth
                                   else (fmt.RGB_CODEC, fmt.RGB_PIX_FMT, fmt.RGB_OPTIONS))
        self._stream = self._container.add_stream(codec, rate=fmt.FPS, options=dict(options))
        self._stream.width, self._stream.height, self._stream.pix_fmt = fmt.WIDTH, fmt.HEIGHT, pix_fmt
        self._stream.time_base = Fraction(1, fmt.FPS)
        self._stream.thread_count = 1  # the same bytes however many cores

    def add(self, image: np.ndarray) -> None:
        import av

        if self.depth:
            frame = av.VideoFrame.from_ndarray(quantize_depth_mm(image), format=fmt.DEPTH_PIX_FMT)
        else:
            frame = av.VideoFrame.from_ndarray(np.ascontiguousarray(image, dtype=np.uint8), format="rgb24")
        frame.pts = self.frames
        frame.time_base = Fraction(1, fmt.FPS)
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self.frames += 1

    def close(self) -> int:
        for packet in self._stream.encode(None):
            self._container.mux(packet)
        self._container.close()
        return self.frames

    def abort(self) -> None:
        try:
            self._container.close()
        except Exception:  # noqa: BLE001 - discarding anyway
            pass


def frame_count(path: Path) -> int:
    import av

    with av.open(str(path)) as c:
        return sum(1 for _ in c.demux(c.streams.video[0]) if _.size)


def concatenate(parts: list[Path], out: Path, frames: list[int]) -> list[float]:
    """Join ``parts`` (mp4s of one codec, ``frames[i]`` frames each at FPS) into ``out`` by remuxing;
    the start time (s) of each part in ``out``."""
    import av

    starts, elapsed = [], 0
    with av.open(str(out), "w", format="mp4") as dst:
        ostream = None
        for part, n in zip(parts, frames):
            starts.append(elapsed / fmt.FPS)
            with av.open(str(part)) as src:
                istream = src.streams.video[0]
                if ostream is None:
                    ostream = dst.add_stream_from_template(istream)
                    ostream.time_base = istream.time_base
                shift = int(round(Fraction(elapsed, fmt.FPS) / istream.time_base))
                for packet in src.demux(istream):
                    if packet.dts is None:  # the demuxer's end-of-stream marker
                        continue
                    packet.pts += shift
                    packet.dts += shift
                    packet.stream = ostream
                    dst.mux(packet)
            elapsed += int(n)
    return starts
