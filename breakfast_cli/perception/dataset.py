"""Synthetic captures for training (even seeds) and evaluation (odd seeds), ravens-style.

One capture: a table of the household chosen by the seed, 3-8 random catalog objects set
on it at random non-overlapping positions and yaws (every other object out of the house),
for training 0-2 clutter primitives of random shape, size and colour, a random viewpoint
from the table's robot side (base pose, torso, head pan/tilt) and random lighting.
The renderer's label mask gives the ground truth: which pixels are which object.  It is
used to label training segments and to score, never by the detector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from breakfast_cli.world.camera import FETCH_HEAD, Frame, Intrinsics, head_camera_pose, look_at, render_rgbd
from breakfast_cli.world.world import World

MIN_VISIBLE_PX = 150  # objects showing fewer pixels are "hidden": not expected to be found
GAP = 0.02  # m between object footprints
EDGE = 0.02  # m from the table edge


def train_seed(base: int, i: int) -> int:
    return 2 * (base * 100_000 + i)


def eval_seed(base: int, i: int) -> int:
    return 2 * (base * 100_000 + i) + 1


@dataclass
class Truth:
    name: str
    position: tuple[float, float, float]
    visible_px: int
    body: int
    truncated: bool = False  # its pixels touch the image border
    min_px: int = MIN_VISIBLE_PX  # MIN_VISIBLE_PX at 640x480, scaled with the image's pixel count

    @property
    def expected(self) -> bool:
        """Fully in the frame and not hidden: a detector should find it."""
        return self.visible_px >= self.min_px and not self.truncated


@dataclass
class Capture:
    seed: int
    table: str
    frame: Frame
    truth: list[Truth]
    clutter: list[int]  # clutter body ids


def _footprint(obj, yaw):
    sx, sy = obj.size[0], obj.size[1]
    return sx, sy, yaw


def _overlaps(a, b) -> bool:
    import cv2

    ra = ((a[0], a[1]), (a[2] + GAP, a[3] + GAP), math.degrees(a[4]))
    rb = ((b[0], b[1]), (b[2] + GAP, b[3] + GAP), math.degrees(b[4]))
    kind, _ = cv2.rotatedRectangleIntersection(ra, rb)
    return kind != cv2.INTERSECT_NONE


def _table_local_point(rng, t, sx, sy, yaw):
    # half extents of the rotated footprint, to keep it on the top
    ex = abs(math.cos(yaw)) * sx / 2 + abs(math.sin(yaw)) * sy / 2
    ey = abs(math.sin(yaw)) * sx / 2 + abs(math.cos(yaw)) * sy / 2
    hx, hy = t.size[0] / 2 - EDGE - ex, t.size[1] / 2 - EDGE - ey
    if hx <= 0 or hy <= 0:
        return None
    return rng.uniform(-hx, hx), rng.uniform(-hy, hy)


def _robot_side(t):
    """Unit vector from the table centre toward where the robot stands (its approach)."""
    d = np.array(t.approach[:2]) - np.array(t.center)
    return d / max(np.linalg.norm(d), 1e-9)


def random_view(rng, t):
    """A base pose on the table's robot side, torso height, head aimed at the table top."""
    side = _robot_side(t)
    lateral = np.array([-side[1], side[0]])
    half_depth = abs(side @ np.array([math.cos(t.yaw), math.sin(t.yaw)])) * t.size[0] / 2 + \
        abs(side @ np.array([-math.sin(t.yaw), math.cos(t.yaw)])) * t.size[1] / 2
    gap = rng.uniform(0.45, 0.8)
    base_xy = np.array(t.center) + side * (half_depth + gap) + lateral * rng.uniform(-0.3, 0.3)
    yaw = math.atan2(-side[1], -side[0]) + rng.uniform(-0.15, 0.15)
    torso = rng.uniform(0.0, 0.386)
    target = np.array(t.center) + lateral * rng.uniform(-0.3, 0.3) + side * rng.uniform(-0.1, 0.1)
    base = (float(base_xy[0]), float(base_xy[1]), float(yaw))
    pan, tilt = look_at(base, (target[0], target[1], t.size[2]), torso)
    return base, pan + rng.uniform(-0.05, 0.05), tilt + rng.uniform(-0.05, 0.05), torso


def _clutter_body(world: World, rng, t, placed) -> int | None:
    from breakfast_cli.world.objects import Part, create_parts_body

    kind = rng.choice(["box", "cylinder", "sphere"])
    sx, sy, sz = rng.uniform(0.03, 0.12), rng.uniform(0.03, 0.12), rng.uniform(0.02, 0.15)
    if kind == "sphere":
        sx = sy = sz = rng.uniform(0.03, 0.09)
        part = Part("sphere", (sx / 2,))
    elif kind == "cylinder":
        sy = sx
        part = Part("cylinder", (sx / 2, sz))
    else:
        part = Part("box", (sx / 2, sy / 2, sz / 2))
    yaw = rng.uniform(-math.pi, math.pi)
    for _ in range(30):
        at = _table_local_point(rng, t, sx, sy, yaw)
        if at is None:
            return None
        x, y = t.to_world(at)
        rect = (x, y, sx, sy, yaw + t.yaw)
        if not any(_overlaps(rect, r) for r in placed):
            placed.append(rect)
            colour = (*rng.uniform(0, 1, 3), 1.0)
            return create_parts_body([part], world.client, 0.0, colour, (x, y, t.size[2] + sz / 2), yaw + t.yaw)
    return None


def make_capture(world: World, seed: int, clutter: bool = False, labels: bool = True,
                 intrinsics: Intrinsics = FETCH_HEAD) -> Capture:
    """Set up and render one capture on `world` (objects are moved; call again to reuse)."""
    import pybullet as p

    rng = np.random.default_rng(seed)
    tables = list(world.scene.tables.values())
    weights = np.array([2.0 if t.role == "dining" else 1.0 for t in tables])
    t = tables[rng.choice(len(tables), p=weights / weights.sum())]
    for name in world.bodies:
        if not world.is_parked(name):
            world.park(name)
    names = world.catalog.names
    n = int(rng.integers(3, 9))
    chosen = [names[i] for i in rng.choice(len(names), size=n, replace=False)]
    placed_rects, on = [], []
    for name in chosen:
        obj = world.catalog.get(name)
        yaw = rng.uniform(-math.pi, math.pi)
        for _ in range(60):
            at = _table_local_point(rng, t, obj.size[0], obj.size[1], yaw)
            if at is None:
                break
            pos, wyaw = world.rest_pose(name, t.name, at, yaw)
            rect = (pos[0], pos[1], obj.size[0], obj.size[1], wyaw)
            if not any(_overlaps(rect, r) for r in placed_rects):
                placed_rects.append(rect)
                world.set_object_pose(name, pos, wyaw)
                on.append(name)
                break
    extra = []
    if clutter:
        for _ in range(int(rng.integers(0, 3))):
            b = _clutter_body(world, rng, t, placed_rects)
            if b is not None:
                extra.append(b)
    base, pan, tilt, torso = random_view(rng, t)
    pose = head_camera_pose(base, pan, tilt, torso)
    frame = render_rgbd(world.client, pose, seed=int(rng.integers(0, 2**31)), intrinsics=intrinsics, labels=True)
    min_px = int(round(MIN_VISIBLE_PX * intrinsics.width * intrinsics.height / (FETCH_HEAD.width * FETCH_HEAD.height)))
    truth = []
    for name in on:
        body = world.bodies[name]
        ys, xs = np.nonzero(frame.label_mask == body)
        h, w = frame.label_mask.shape
        cut = bool(len(xs)) and (xs.min() <= 0 or ys.min() <= 0 or xs.max() >= w - 1 or ys.max() >= h - 1)
        truth.append(Truth(name, world.object_pose(name)[0], int(len(xs)), body, cut, min_px))
    cap = Capture(seed, t.name, frame, truth, extra)
    for b in extra:
        p.removeBody(b, physicsClientId=world.client)
    if not labels:
        frame.label_mask = None
    return cap
