"""The simulated base laser (world side): a planar scan by PyBullet ray casts.

    spec = FETCH_LASER                                  # breakfast_cli.body.sensors, re-exported here
    ranges = scan(client, true_base_pose, spec, rng, ignore_body=robot.body)
    # float ranges (m), one per beam_angles(spec); exactly spec.max_range where nothing returned
    ranges = scan(client, true_base_pose, spec, rng, ignore_body=robot.body, beams=[0, 22, ...])
    # only those beams cast (the rest NaN, "not measured"); each cast beam reads exactly what the
    # full scan would have, and the random stream moves on exactly as far

Rays leave from the laser's mount (spec.mount_x ahead of the base centre, spec.mount_z up) in
the horizontal plane, against everything in the world at that height (walls, table legs, and
whatever else lies on the floor).  The robot's own body is looked through: a ray that meets
`ignore_body` is cast on from just beyond that point (on Fetch the laser looks out of a slot
in its base shell).  Each range gets seeded Gaussian noise with the datasheet's statistical
error; the noise is drawn for every beam, hit or not, so the random stream does not depend on
the scene.  `range_bias` is this unit's systematic range error (world/flaws.py), added to
every return.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.body.sensors import FETCH_LASER, LaserSpec, beam_angles

__all__ = ["FETCH_LASER", "LaserSpec", "beam_angles", "scan"]

# A ray that meets the ignored body is cast on from a little beyond the hit.  Bullet reports a
# ray that starts just inside a convex shape's surface as hitting it again at distance 0, so
# the step grows (1 mm, doubling, at most 2 cm: no thinner than a table leg's half width).
_RECASTS = 16
_EPS, _MAX_STEP = 1e-3, 0.02


def scan(client: int, base_pose, spec: LaserSpec, rng: np.random.Generator, ignore_body: int | None = None,
         beams=None, range_bias: float = 0.0) -> np.ndarray:
    import pybullet as p

    x, y, yaw = base_pose
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy, oz = x + c * spec.mount_x, y + s * spec.mount_x, spec.mount_z
    world = yaw + beam_angles(spec)
    n_all = len(world)
    # every beam's direction, then the ones cast (a vectorised cos of a shorter array need not
    # round alike in its last bit)
    dirs = np.stack([np.cos(world), np.sin(world), np.zeros_like(world)], axis=1)
    if beams is not None:  # a localiser reads 30 of 661 beams: cast only those
        beams = np.unique(np.asarray(beams, dtype=np.int64))
        if len(beams) and (beams[0] < 0 or beams[-1] >= n_all):
            raise ValueError(f"beam indices run from 0 to {n_all - 1}")
        world, dirs = world[beams], dirs[beams]
    start = np.array([ox, oy, oz]) + np.zeros_like(dirs)
    travelled = np.zeros(len(world))  # distance from the mount to each ray's current start
    passes = np.zeros(len(world), dtype=int)  # times each ray went on through the ignored body
    ranges = np.full(len(world), spec.max_range)
    todo = np.arange(len(world))
    for _ in range(_RECASTS + 1):
        if not len(todo):
            break
        remaining = spec.max_range - travelled[todo]
        ends = start[todo] + dirs[todo] * remaining[:, None]
        hits = p.rayTestBatch(start[todo].tolist(), ends.tolist(), physicsClientId=client)
        # the hits as arrays (one ray's arithmetic as before, all rays at once)
        body = np.fromiter((h[0] for h in hits), dtype=np.int64, count=len(hits))
        frac = np.fromiter((h[2] for h in hits), dtype=np.float64, count=len(hits))
        d = frac * (spec.max_range - travelled[todo])
        hit = body >= 0
        own = hit & (body == ignore_body) if ignore_body is not None else np.zeros(len(todo), dtype=bool)
        done = todo[hit & ~own]
        ranges[done] = travelled[done] + d[hit & ~own]
        k = todo[own]
        step = d[own] + np.minimum(_EPS * 2.0 ** passes[k], _MAX_STEP)
        passes[k] += 1
        travelled[k] += step
        start[k] = start[k] + dirs[k] * step[:, None]
        todo = k[travelled[k] < spec.max_range]
    # the noise of every beam is drawn, cast or not, so the stream does not depend on which were
    noise = rng.normal(0.0, spec.range_sigma, n_all) if spec.range_sigma > 0 else np.zeros(n_all)
    if beams is not None:
        noise = noise[beams]
    returned = ranges < spec.max_range
    ranges[returned] = np.clip(ranges[returned] + noise[returned] + range_bias, spec.min_range,
                               np.nextafter(spec.max_range, 0.0))
    if beams is None:
        return ranges
    out = np.full(n_all, np.nan)
    out[beams] = ranges
    return out
