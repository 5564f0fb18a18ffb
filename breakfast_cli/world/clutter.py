"""The household's starting layout: seeded jitter that keeps clear of neighbours, and the
scene's distractors (clutter that is no catalog object) as bodies.

    jitter = LayoutJitter(scene, catalog)
    at, yaw = jitter.draw(name, rng, jitter_xy, jitter_yaw)   # local (x, y) and yaw on its table
    add_distractors(world, jitter, seed, jitter_xy, jitter_yaw)  # fills world.distractors

A jittered pose is redrawn (a bounded number of times) when it would put the object inside a
neighbour or over the table's edge, and falls back to the scene's own pose, which the scene
loader checked.  On a layout with room to spare the first draw always fits, so the random
stream, and every pose, is what it was before this check existed.
"""

from __future__ import annotations

import numpy as np

from breakfast_cli.house.footprint import footprint, overhang, separation
from breakfast_cli.house.scene import MIN_GAP

MAX_DRAWS = 12


class LayoutJitter:
    def __init__(self, scene, catalog):
        self.scene = scene
        self.things = {}  # name -> (table, shape, size, at, yaw): everything the scene stands up
        for name, place in scene.objects.items():
            obj = catalog.get(name)
            self.things[name] = (place.table, obj.shape, obj.size, place.at, place.yaw)
        for d in scene.distractors.values():
            self.things[d.name] = (d.table, d.shape, d.size, d.at, d.yaw)
        # footprints as they stand now: nominal until drawn
        self.current = {n: footprint(s, sz, at[0], at[1], yaw) for n, (_, s, sz, at, yaw) in self.things.items()}

    def _fits(self, name, fp) -> bool:
        table, *_ = self.things[name]
        t = self.scene.tables[table]
        if overhang(fp, t.size[0] / 2, t.size[1] / 2) > 0:
            return False
        return all(separation(fp, self.current[other]) >= MIN_GAP
                   for other, (otable, *_) in self.things.items() if other != name and otable == table)

    def draw(self, name, rng, jitter_xy: float, jitter_yaw: float):
        """(local (x, y), yaw) of `name` on its table: its scene pose plus seeded jitter."""
        _, shape, size, at, yaw = self.things[name]
        for _ in range(MAX_DRAWS):
            dx, dy = rng.uniform(-jitter_xy, jitter_xy, 2)
            dyaw = rng.uniform(-jitter_yaw, jitter_yaw)
            x, y, a = at[0] + dx, at[1] + dy, yaw + dyaw
            fp = footprint(shape, size, x, y, a)
            if self._fits(name, fp):
                self.current[name] = fp
                return (float(x), float(y)), float(a)
        return at, yaw


def add_distractors(world, jitter: LayoutJitter, seed: int, jitter_xy: float, jitter_yaw: float) -> None:
    """The scene's distractors as bodies on their tables (world.distractors), jittered from an
    RNG of their own so the catalog objects' poses do not depend on them."""
    import pybullet as p

    from breakfast_cli.world.objects import create_object_body

    rng = np.random.default_rng((seed, 0xD15))
    for d in world.scene.distractors.values():
        at, yaw = jitter.draw(d.name, rng, jitter_xy, jitter_yaw)
        t = world.scene.tables[d.table]
        x, y = t.to_world(at)
        z = t.size[2] + d.size[2] / 2 + 0.001
        body = create_object_body(d.as_object(), world.client, (x, y, z), t.yaw + yaw)
        # never asleep: a sleeping body acts as a static one against the robot's fingers
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                         physicsClientId=world.client)
        world.distractors[d.name] = body


def relayout(world, rng, jitter_xy: float, jitter_yaw: float) -> None:
    """Stand every scene object and distractor up again where the scene puts it, with fresh
    jitter from `rng` (a new capture of the same household; nothing is simulated)."""
    import pybullet as p

    jitter = LayoutJitter(world.scene, world.catalog)
    for obj in world.catalog.objects:
        place = world.scene.objects.get(obj.name)
        if place is None:
            continue
        at, yaw = jitter.draw(obj.name, rng, jitter_xy, jitter_yaw)
        pos, wyaw = world.rest_pose(obj.name, place.table, at, yaw)
        world.unpark(obj.name)
        world.set_object_pose(obj.name, (pos[0], pos[1], pos[2] + 0.001), wyaw)
    for d in world.scene.distractors.values():
        at, yaw = jitter.draw(d.name, rng, jitter_xy, jitter_yaw)
        t = world.scene.tables[d.table]
        x, y = t.to_world(at)
        body = world.distractors[d.name]
        p.changeDynamics(body, -1, mass=d.mass, physicsClientId=world.client)
        p.resetBasePositionAndOrientation(body, [x, y, t.size[2] + d.size[2] / 2 + 0.001],
                                          p.getQuaternionFromEuler((0, 0, t.yaw + yaw)), physicsClientId=world.client)


def park_distractors(world, park_z: float) -> None:
    """Take the scene's distractors out of the house (below the floor, physics frozen)."""
    import pybullet as p

    for i, body in enumerate(world.distractors.values()):
        p.changeDynamics(body, -1, mass=0.0, physicsClientId=world.client)
        p.resetBasePositionAndOrientation(body, [i * 1.0, 5.0, park_z], [0, 0, 0, 1], physicsClientId=world.client)
