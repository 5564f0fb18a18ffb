"""Planar poses (x, y, yaw) in metres and radians: composing them and the motion between two."""

from __future__ import annotations

import math


def compose(a, b):
    """Pose a followed by the relative motion b (b expressed in a's frame)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2]))


def between(a, b):
    """The relative motion from pose a to pose b, in a's frame (b as seen from a)."""
    c, s = math.cos(a[2]), math.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    return (c * dx + s * dy, -s * dx + c * dy, wrap(b[2] - a[2]))


def wrap(a: float) -> float:
    """An angle into [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi
