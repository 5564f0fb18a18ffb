"""What a detector reports, and the checks and suppression every detector shares.

`Detection(label, score, box=(x, y, w, h) pixels, position=(x, y, z) world metres or None)`.
Kept apart from the detectors so the built-in one (detector.py) and YOLO (yolo.py) both use
it without importing each other.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from breakfast_cli.base.errors import BreakfastError

NMS_RADIUS = 0.06  # m: two detections of one label closer than this are one object
# The label of a detection that is "none of mine": something standing on the table that the
# detector takes for no catalog object (it is reported only by a detector asked to, below).
UNKNOWN = "unknown"


@dataclass
class Detection:
    label: str
    score: float
    box: tuple[int, int, int, int]  # x, y, w, h in pixels
    position: tuple[float, float, float] | None  # world, metres

    def as_dict(self) -> dict:
        d = asdict(self)
        d["score"] = round(float(self.score), 4)
        d["box"] = [int(v) for v in self.box]
        d["position"] = None if self.position is None else [round(float(v), 4) for v in self.position]
        return d


def enable_open_set(detect):
    """(the detect callable asking for "none of mine" answers, whether it can): for a
    detector that can answer so (its `detect` takes `open_set`), what it takes for none of
    its objects comes back as UNKNOWN detections, so that a robot can weigh a catalog label
    against them; anything else (a YOLO knows only its classes, a wrapper its own mind) is
    handed back as it is.  The detector itself is left alone: a cached detector shared with
    teaching keeps answering only with its catalog."""
    import functools

    owner = getattr(detect, "__self__", None)
    if owner is None and hasattr(detect, "report_unknown"):
        owner = detect
    if owner is None or not hasattr(owner, "report_unknown"):
        return detect, False
    return functools.partial(owner.detect, open_set=True), True


def nms(dets: list[Detection]) -> list[Detection]:
    """Keep the best-scoring detection of a label among those within NMS_RADIUS of it."""
    kept: list[Detection] = []
    for d in sorted(dets, key=lambda d: -d.score):
        if d.position is not None and any(
                k.label == d.label and k.position is not None and
                math.dist(k.position[:2], d.position[:2]) < NMS_RADIUS for k in kept):
            continue
        kept.append(d)
    return kept


def check_image(rgb, depth=None, intr=None):
    if not isinstance(rgb, np.ndarray) or rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise BreakfastError("the RGB image must be an H x W x 3 8-bit image")
    if depth is not None and depth.shape != rgb.shape[:2]:
        raise BreakfastError(
            f"the depth image is {depth.shape[1]}x{depth.shape[0]} but the RGB image is "
            f"{rgb.shape[1]}x{rgb.shape[0]}: they must be the same size")
