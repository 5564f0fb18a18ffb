"""Reading image and depth files a user hands us, with limits (as yamlio does for documents).

* through yamlio.read_bytes: a regular file of at most MAX_IMAGE_BYTES (no FIFO, device, directory);
* a PNG or JPEG header that claims more than MAX_SIDE pixels a side is refused before decoding
  (a 50,000 x 50,000 "decompression bomb" is 7.5 GB of pixels);
* a PNG's chunks are walked first, lengths and CRCs checked: OpenCV 4.14 spends 12-15 s on a
  185-byte PNG whose IDAT claims 3 GB (found by bench/bench_fuzz.py); a corrupt PNG never reaches it;
* OpenCV's and libpng's own complaints on corrupt data are kept off the terminal (they write to
  the process's stderr themselves): the user gets our one line instead;
* a .npy is opened as a memory map, so a header that claims a 40 GB array costs nothing, and its
  shape and dtype are checked before anything is copied; pickled objects are never loaded.
"""

from __future__ import annotations

import contextlib
import os
import struct
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError

MAX_IMAGE_BYTES = 256 * 2**20
MAX_SIDE = 16384  # pixels; the camera files' own bound


@contextlib.contextmanager
def quiet_native_stderr():
    """Silence what C libraries print on file descriptor 2 (libpng: 'libpng error: ...')."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def header_size(data: bytes) -> tuple[int, int] | None:
    """(width, height) from a PNG IHDR or a JPEG SOF marker; None for other formats or no header."""
    if data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) >= 24 and data[12:16] == b"IHDR":
        return struct.unpack(">II", data[16:24])
    if data[:2] == b"\xff\xd8":
        i = 2
        while i + 9 < len(data):
            if data[i] != 0xFF:
                return None
            marker = data[i + 1]
            if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7:
                i += 2
                continue
            length = struct.unpack(">H", data[i + 2:i + 4])[0]
            if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
                h, w = struct.unpack(">HH", data[i + 5:i + 9])
                return w, h
            i += 2 + length
    return None


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_fault(data: bytes) -> str | None:
    """Why a PNG's chunk structure is broken (a length past the end, a bad CRC, no IHDR first or
    no IEND), or None when it is sound."""
    import zlib

    i, first = len(PNG_SIGNATURE), True
    while i + 12 <= len(data):
        length = struct.unpack(">I", data[i:i + 4])[0]
        kind = data[i + 4:i + 8]
        end = i + 12 + length
        if end > len(data):
            return f"chunk {kind!r} claims {length} bytes past the end of the file"
        if struct.unpack(">I", data[end - 4:end])[0] != zlib.crc32(data[i + 4:end - 4]):
            return f"chunk {kind!r} fails its CRC"
        if first and kind != b"IHDR":
            return "it does not start with IHDR"
        if kind == b"IEND":
            return None
        first, i = False, end
    return "it ends before IEND"


def decode_image(path: Path, flags: int, what: str) -> np.ndarray:
    """An image file decoded by OpenCV, or a one-line BreakfastError naming ``what`` (--image, --depth)."""
    import cv2

    from breakfast_cli.base.yamlio import Limits, read_bytes

    try:
        data = read_bytes(path, Limits(max_bytes=MAX_IMAGE_BYTES))
    except BreakfastError as exc:
        raise BreakfastError(f"{what} {exc}") from None
    if data.startswith(PNG_SIGNATURE):
        fault = png_fault(data)
        if fault:
            raise BreakfastError(f"{what} {path} is a corrupt PNG: {fault}")
    size = header_size(data)
    if size is not None and not (0 < size[0] <= MAX_SIDE and 0 < size[1] <= MAX_SIDE):
        raise BreakfastError(f"{what} {path} claims {size[0]}x{size[1]} pixels; at most {MAX_SIDE} a side")
    try:
        with quiet_native_stderr():
            img = cv2.imdecode(np.frombuffer(data, np.uint8), flags) if data else None
    except cv2.error:
        img = None
    if img is None:
        raise BreakfastError(f"{what} {path} is not an image OpenCV can read (PNG, JPEG, ...)")
    return img


def load_npy(path: Path, what: str) -> np.ndarray:
    """A numeric 2-D .npy array of at most MAX_SIDE a side, as float32."""
    from breakfast_cli.base.yamlio import Limits, check_file

    try:
        check_file(path, Limits(max_bytes=MAX_IMAGE_BYTES))
    except BreakfastError as exc:
        raise BreakfastError(f"{what} {exc}") from None
    try:
        arr = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError, TypeError, struct.error, SyntaxError):
        raise BreakfastError(f"{what} {path} is not a readable .npy array") from None
    if not isinstance(arr, np.ndarray) or arr.ndim != 2 or not (np.issubdtype(arr.dtype, np.integer)
                                                               or np.issubdtype(arr.dtype, np.floating)):
        raise BreakfastError(f"{what} {path} must be a 2-D array of numbers (metres)")
    if not all(0 < s <= MAX_SIDE for s in arr.shape):
        raise BreakfastError(f"{what} {path} is {arr.shape[1]}x{arr.shape[0]}; at most {MAX_SIDE} a side")
    try:
        return np.array(arr, dtype=np.float32)
    except (ValueError, OSError):
        raise BreakfastError(f"{what} {path} is not a readable .npy array") from None
