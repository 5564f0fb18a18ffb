"""Joint-space motion planning on plain callables (no simulator in here).

In the style of caelan/pybullet-planning: the planner knows configurations only
as tuples of floats and the world only through callables, so it is tested in
milliseconds with toy obstacles and used by the robot with PyBullet collision
checks.

    plan_motion(start, goal, sample_fn, distance_fn, extend_fn, collision_fn,
                rng=None, max_iterations=2000, max_time=2.0, smooth=50) -> list[conf] | None
        direct straight-line path when it is free, else RRT-Connect, then shortcut
        smoothing.  Returns the path (start first, goal last) or None (a reported failure,
        bounded by max_iterations and max_time).
    rrt_connect(start, goal, sample_fn, distance_fn, extend_fn, collision_fn, rng, ...)
    straight_path_free(a, b, extend_fn, collision_fn) -> bool
    shortcut(path, extend_fn, collision_fn, rng, iterations) -> path
    interpolate_extend(resolution) -> extend_fn   # evenly spaced steps of <= resolution rad
    euclidean(a, b) -> float
    box_sampler(lows, highs, rng) -> sample_fn

Callables: sample_fn() -> conf; distance_fn(a, b) -> float; extend_fn(a, b) -> iterable
of confs from a (exclusive) to b (inclusive); collision_fn(conf) -> True when in collision.
"""

from __future__ import annotations

import math
import time

import numpy as np


def euclidean(a, b) -> float:
    return float(math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b))))


def interpolate_extend(resolution: float = 0.05):
    def extend(a, b):
        n = max(1, int(math.ceil(max(abs(x - y) for x, y in zip(a, b)) / resolution)))
        for i in range(1, n + 1):
            t = i / n
            yield tuple(x + (y - x) * t for x, y in zip(a, b))

    return extend


def box_sampler(lows, highs, rng):
    lows, highs = np.asarray(lows, float), np.asarray(highs, float)

    def sample():
        return tuple(float(v) for v in rng.uniform(lows, highs))

    return sample


def straight_path_free(a, b, extend_fn, collision_fn) -> bool:
    return not any(collision_fn(q) for q in extend_fn(a, b))


class _Tree:
    def __init__(self, root):
        self.nodes = [tuple(root)]
        self.parent = [-1]

    def nearest(self, q, distance_fn) -> int:
        return min(range(len(self.nodes)), key=lambda i: distance_fn(self.nodes[i], q))

    def add(self, q, parent: int) -> int:
        self.nodes.append(tuple(q))
        self.parent.append(parent)
        return len(self.nodes) - 1

    def path_to(self, i: int) -> list:
        out = []
        while i >= 0:
            out.append(self.nodes[i])
            i = self.parent[i]
        return out[::-1]


def _extend_toward(tree, q, distance_fn, extend_fn, collision_fn, step_limit):
    """Grow `tree` from its node nearest `q` toward `q`; returns (last index, reached)."""
    i = tree.nearest(q, distance_fn)
    last = i
    for k, c in enumerate(extend_fn(tree.nodes[i], q)):
        if collision_fn(c):
            return last, False
        last = tree.add(c, last)
        if k + 1 >= step_limit:
            return last, distance_fn(c, q) < 1e-9
    return last, True


def rrt_connect(start, goal, sample_fn, distance_fn, extend_fn, collision_fn, rng=None,
                max_iterations: int = 2000, max_time: float = 2.0, step_limit: int = 10, goal_bias: float = 0.1):
    """Bidirectional RRT (Kuffner & LaValle 2000).  None when no path within the bounds."""
    rng = rng if rng is not None else np.random.default_rng(0)
    if collision_fn(start) or collision_fn(goal):
        return None
    ta, tb = _Tree(start), _Tree(goal)
    t0 = time.monotonic()
    for it in range(max_iterations):
        if time.monotonic() - t0 > max_time:
            return None
        target = tb.nodes[0] if rng.random() < goal_bias else sample_fn()
        ia, _ = _extend_toward(ta, target, distance_fn, extend_fn, collision_fn, step_limit)
        qa = ta.nodes[ia]
        ib, reached = _extend_toward(tb, qa, distance_fn, extend_fn, collision_fn, 10 ** 6)
        if reached and distance_fn(tb.nodes[ib], qa) < 1e-9:
            pa, pb = ta.path_to(ia), tb.path_to(ib)
            path = pa + pb[::-1][1:]
            if ta.nodes[0] != tuple(start):
                path = path[::-1]
            return path
        ta, tb = tb, ta
    return None


def shortcut(path, extend_fn, collision_fn, rng, iterations: int = 50):
    path = list(path)
    for _ in range(iterations):
        if len(path) <= 2:
            break
        i, j = sorted(rng.choice(len(path), 2, replace=False))
        if j - i <= 1:
            continue
        if straight_path_free(path[i], path[j], extend_fn, collision_fn):
            path = path[: i + 1] + path[j:]
    return path


def plan_motion(start, goal, sample_fn, distance_fn, extend_fn, collision_fn, rng=None,
                max_iterations: int = 2000, max_time: float = 2.0, smooth: int = 50):
    """A collision-free joint path from start to goal, or None (bounded in iterations and time)."""
    rng = rng if rng is not None else np.random.default_rng(0)
    start, goal = tuple(start), tuple(goal)
    if collision_fn(start) or collision_fn(goal):
        return None
    if straight_path_free(start, goal, extend_fn, collision_fn):
        return [start, goal]
    path = rrt_connect(start, goal, sample_fn, distance_fn, extend_fn, collision_fn, rng,
                       max_iterations=max_iterations, max_time=max_time)
    if path is None:
        return None
    return shortcut(path, extend_fn, collision_fn, rng, smooth)
