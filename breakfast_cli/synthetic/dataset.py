"""Synthetic captures for training (even seeds) and evaluation (odd seeds), ravens-style.

Two kinds of capture, both from a random viewpoint on a table's robot side (base pose,
torso, head pan/tilt) under random lighting:

- an arrangement (`make_capture`): a table of the household chosen by the seed, 3-8 random
  catalog objects set on it at random non-overlapping positions and yaws (every other
  object and distractor out of the house); for training, 0-2 clutter primitives of random
  shape, size and colour.  `crowded=True` (training) packs 6-12 objects a few millimetres
  apart up to the table's edge among 2-6 decoys (synthetic/decoys.py), so objects hide
  each other;
- the household as it stands (`household_capture`): every object and distractor where the
  scene file puts it, with fresh seeded jitter, one table in view.  This is how the
  cluttered household is evaluated.

The renderer's label mask gives the ground truth: which pixels are which object.  It is
used to label training segments and to score, never by the detector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.body.camera import FETCH_HEAD, Frame, Intrinsics, head_camera_pose, look_at
from breakfast_cli.world.camera import render_rgbd
from breakfast_cli.world.world import World

MIN_VISIBLE_PX = 150  # objects showing fewer pixels are "hidden": not expected to be found
GAP = 0.02  # m between object footprints
EDGE = 0.02  # m from the table edge
CROWDED_GAP = (0.003, 0.012)  # m, drawn per crowded capture
CROWDED_EDGE = 0.004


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
    scored: bool = True  # False: on another table than the one in view (seen in passing)
    min_px: int = MIN_VISIBLE_PX  # MIN_VISIBLE_PX at 640x480, scaled with the image's pixel count

    @property
    def expected(self) -> bool:
        """On the table in view, fully in the frame and not hidden: a detector should find it."""
        return self.scored and self.visible_px >= self.min_px and not self.truncated


@dataclass
class Capture:
    seed: int
    table: str
    frame: Frame
    truth: list[Truth]
    clutter: list[int]  # clutter body ids
    distractors: list[Truth] = field(default_factory=list)  # visible non-catalog things on the table


def _footprint(obj, yaw):
    sx, sy = obj.size[0], obj.size[1]
    return sx, sy, yaw


def _overlaps(a, b, gap: float = GAP) -> bool:
    import cv2

    ra = ((a[0], a[1]), (a[2] + gap, a[3] + gap), math.degrees(a[4]))
    rb = ((b[0], b[1]), (b[2] + gap, b[3] + gap), math.degrees(b[4]))
    kind, _ = cv2.rotatedRectangleIntersection(ra, rb)
    return kind != cv2.INTERSECT_NONE


def _table_local_point(rng, t, sx, sy, yaw, edge: float = EDGE):
    # half extents of the rotated footprint, to keep it on the top
    ex = abs(math.cos(yaw)) * sx / 2 + abs(math.sin(yaw)) * sy / 2
    ey = abs(math.sin(yaw)) * sx / 2 + abs(math.cos(yaw)) * sy / 2
    hx, hy = t.size[0] / 2 - edge - ex, t.size[1] / 2 - edge - ey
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


def _truth_of(frame, world, name, body, scored=True) -> Truth:
    ys, xs = np.nonzero(frame.label_mask == body)
    h, w = frame.label_mask.shape
    cut = bool(len(xs)) and (xs.min() <= 0 or ys.min() <= 0 or xs.max() >= w - 1 or ys.max() >= h - 1)
    min_px = int(round(MIN_VISIBLE_PX * w * h / (FETCH_HEAD.width * FETCH_HEAD.height)))
    return Truth(name, world.object_pose(name)[0], int(len(xs)), body, cut, scored, min_px)


def _body_truth(frame, world, name, body) -> Truth:
    """Truth of a body that is no world object (a look-alike made for one capture)."""
    import pybullet as p

    pos, _ = p.getBasePositionAndOrientation(body, physicsClientId=world.client)
    ys, xs = np.nonzero(frame.label_mask == body)
    h, w = frame.label_mask.shape
    cut = bool(len(xs)) and (xs.min() <= 0 or ys.min() <= 0 or xs.max() >= w - 1 or ys.max() >= h - 1)
    min_px = int(round(MIN_VISIBLE_PX * w * h / (FETCH_HEAD.width * FETCH_HEAD.height)))
    return Truth(name, tuple(pos), int(len(xs)), body, cut, True, min_px)


def _render(world, rng, t, intrinsics: Intrinsics = FETCH_HEAD):
    base, pan, tilt, torso = random_view(rng, t)
    pose = head_camera_pose(base, pan, tilt, torso)
    return render_rgbd(world.client, pose, seed=int(rng.integers(0, 2**31)), intrinsics=intrinsics, labels=True)


def _place_decoy(world, pool, k, rng, t, placed, gap, edge) -> int | None:
    obj = pool.designs[k]
    yaw = rng.uniform(-math.pi, math.pi)
    for _ in range(30):
        at = _table_local_point(rng, t, obj.size[0], obj.size[1], yaw, edge)
        if at is None:
            return None
        x, y = t.to_world(at)
        rect = (x, y, obj.size[0], obj.size[1], yaw + t.yaw)
        if not any(_overlaps(rect, r, gap) for r in placed):
            placed.append(rect)
            return pool.body(k, (x, y, t.size[2] + obj.size[2] / 2), yaw + t.yaw)
    return None


def make_capture(world: World, seed: int, clutter: bool = False, labels: bool = True, crowded: bool = False,
                 pool=None, intrinsics: Intrinsics = FETCH_HEAD, lookalikes=None, appearances=None) -> Capture:
    """Set up and render one arrangement on `world` (objects are moved; call again to reuse).

    crowded needs a DecoyPool (`pool`) for its decoys.  `lookalikes` (a DecoyPool of
    look-alike designs, synthetic/decoys.lookalike_pool): 1-3 of them stand among the
    objects, each with the catalog object it resembles beside it; they are the capture's
    `distractors` (truth for scoring, never a training label).  `appearances` (a
    synthetic/appearances.AppearancePool): the objects in view wear held-out appearances,
    drawn from a generator of their own (the arrangement is the same as without)."""
    import pybullet as p

    rng = np.random.default_rng(seed)
    tables = list(world.scene.tables.values())
    weights = np.array([2.0 if t.role == "dining" else 1.0 for t in tables])
    t = tables[rng.choice(len(tables), p=weights / weights.sum())]
    for name in world.bodies:
        if not world.is_parked(name):
            world.park(name)
    if world.distractors:
        from breakfast_cli.world.clutter import park_distractors
        from breakfast_cli.world.world import PARK_Z

        park_distractors(world, PARK_Z)
    names = world.catalog.names
    if crowded:
        n = int(rng.integers(6, 13))
        gap, edge = float(rng.uniform(*CROWDED_GAP)), CROWDED_EDGE
    else:
        n = int(rng.integers(3, 9))
        gap, edge = GAP, EDGE
    chosen = [names[i] for i in rng.choice(len(names), size=min(n, len(names)), replace=False)]
    alike = []
    if lookalikes is not None:
        alike = [int(k) for k in rng.choice(len(lookalikes), size=int(rng.integers(1, 4)), replace=False)]
        for k in alike:  # the object it resembles stands in the same arrangement
            source = lookalikes.designs[k].name.removeprefix("like_").rsplit("_", 1)[0]
            if source in names and source not in chosen:
                chosen[int(rng.integers(len(chosen)))] = source
    placed_rects, on, extra = [], [], []
    alike_bodies = []
    decoys = [int(k) for k in rng.choice(len(pool), size=int(rng.integers(2, 7)), replace=False)] if crowded else []
    # crowded: decoys and objects in a random order, so either may end up in front
    order = [("object", c) for c in chosen] + [("decoy", k) for k in decoys]
    if crowded:
        order = [order[i] for i in rng.permutation(len(order))]
    for kind, item in order:
        if kind == "decoy":
            b = _place_decoy(world, pool, item, rng, t, placed_rects, gap, edge)
            if b is not None:
                extra.append(b)
            continue
        name = item
        obj = world.catalog.get(name)
        yaw = rng.uniform(-math.pi, math.pi)
        for _ in range(60):
            at = _table_local_point(rng, t, obj.size[0], obj.size[1], yaw, edge)
            if at is None:
                break
            pos, wyaw = world.rest_pose(name, t.name, at, yaw)
            rect = (pos[0], pos[1], obj.size[0], obj.size[1], wyaw)
            if not any(_overlaps(rect, r, gap) for r in placed_rects):
                placed_rects.append(rect)
                world.set_object_pose(name, pos, wyaw)
                on.append(name)
                break
    for k in alike:
        b = _place_decoy(world, lookalikes, k, rng, t, placed_rects, gap, edge)
        if b is not None:
            extra.append(b)
            alike_bodies.append((lookalikes.designs[k].name, b))
    if clutter:
        for _ in range(int(rng.integers(0, 3))):
            b = _clutter_body(world, rng, t, placed_rects)
            if b is not None:
                extra.append(b)
    if appearances is not None:
        dress = np.random.default_rng((seed, 0xA99E))
        for name in on:
            appearances.dress(name, dress)
    frame = _render(world, rng, t, intrinsics)
    if appearances is not None:
        appearances.undress_all()
    truth = [_truth_of(frame, world, name, world.bodies[name]) for name in on]
    others = [_body_truth(frame, world, name, b) for name, b in alike_bodies]
    cap = Capture(seed, t.name, frame, truth, extra, [o for o in others if o.visible_px > 0])
    for b in extra:
        p.removeBody(b, physicsClientId=world.client)
    if not labels:
        frame.label_mask = None
    return cap


def household_capture(world: World, seed: int, labels: bool = True, intrinsics: Intrinsics = FETCH_HEAD) -> Capture:
    """The household as its scene file sets it out (fresh seeded jitter), one table in view.

    Truth: the catalog objects and distractors standing on that table; objects of other
    tables that show in the background are not scored either way."""
    from breakfast_cli.world.clutter import relayout
    from breakfast_cli.world.world import JITTER_XY, JITTER_YAW

    rng = np.random.default_rng(seed)
    relayout(world, rng, JITTER_XY, JITTER_YAW)
    tables = list(world.scene.tables.values())
    t = tables[int(rng.integers(len(tables)))]
    frame = _render(world, rng, t, intrinsics)
    truth = [_truth_of(frame, world, name, world.bodies[name], scored=place.table == t.name)
             for name, place in world.scene.objects.items()]
    truth = [tr for tr in truth if tr.scored or tr.visible_px > 0]
    distractors = [_truth_of(frame, world, d.name, world.distractors[d.name])
                   for d in world.scene.distractors.values() if d.table == t.name]
    cap = Capture(seed, t.name, frame, truth, [], [d for d in distractors if d.visible_px > 0])
    if not labels:
        frame.label_mask = None
    return cap
