"""Footprints on a table top: an object's outline seen from above, as a rotated rectangle.

Plain math (no numpy), used to validate scene files (nothing may start inside anything else
or over a table's edge) and by the world builder to keep seeded jitter clear of neighbours.
A round object's footprint is the square around its circle with no yaw: turning it changes
nothing, and the square holds the circle.
"""

from __future__ import annotations

import math

ROUND = ("cylinder", "sphere", "hollow_cylinder")

Corners = tuple[tuple[float, float], ...]


def footprint(shape: str, size, x: float, y: float, yaw: float) -> Corners:
    """The four corners of an object of `shape` and `size` standing at (x, y) with `yaw`."""
    sx, sy = (min(size[0], size[1]),) * 2 if shape in ROUND else (size[0], size[1])
    if shape in ROUND:
        yaw = 0.0
    c, s = math.cos(yaw), math.sin(yaw)
    return tuple((x + c * dx - s * dy, y + s * dx + c * dy)
                 for dx, dy in ((-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2)))


def _axes(corners: Corners):
    for i in range(2):
        (x0, y0), (x1, y1) = corners[i], corners[i + 1]
        n = math.hypot(x1 - x0, y1 - y0) or 1.0
        yield (-(y1 - y0) / n, (x1 - x0) / n)


def separation(a: Corners, b: Corners) -> float:
    """The gap between two convex quadrilaterals along their best separating axis (m);
    negative when they overlap (separating axis theorem)."""
    best = -math.inf
    for axis in (*_axes(a), *_axes(b)):
        pa = [axis[0] * x + axis[1] * y for x, y in a]
        pb = [axis[0] * x + axis[1] * y for x, y in b]
        best = max(best, min(pb) - max(pa), min(pa) - max(pb))
    return best


def overhang(corners: Corners, half_x: float, half_y: float) -> float:
    """How far (m) the footprint, in a table's own frame, sticks out over its top's edges."""
    return max(0.0, max(max(abs(x) - half_x, abs(y) - half_y) for x, y in corners))
