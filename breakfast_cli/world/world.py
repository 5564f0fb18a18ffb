"""The PyBullet household built from sim_scenes/household.yaml and data/objects.yaml.

Plain API for the robot and executor (issue 5) and for perception:

    from breakfast_cli.world.world import open_world

    with open_world(scene, catalog, seed=0) as world:     # connects DIRECT, builds, settles
        world.client                       # the physicsClientId (pass it explicitly everywhere)
        world.bodies                       # {object name: body id}
        world.distractors                  # {distractor name: body id} (the scene's clutter)
        world.table_bodies                 # {table name: body id} (static)
        world.floor, world.walls           # body ids (walls: a list)
        world.table_top_z("dining")        # z of a table's top surface
        world.object_pose("milk")          # ((x, y, z), (qx, qy, qz, qw)) - ground truth, for
                                           # physics and SCORING only, never for perception
        world.rest_pose("milk", "dining", (0.18, 0.0), yaw)   # where the object rests there
        world.set_object_pose("milk", pos, yaw)               # teleport (the user's hand)
        world.place_on_dining(["milk", "cup"], rng)           # the user sets those objects on
                                           # the dining slots; returns {name: slot index}
        world.on_table("milk")             # name of the table the object rests on, or None
        world.park("milk")                 # take it out of the house (off-stage, not rendered)
        world.step(seconds)                # simulate (240 Hz)

`build_world(scene, catalog, seed, client_id)` does the building on a client you own.
Object body frames are the centres of their bounding boxes; an object resting upright on a
table has z = top + size_z / 2.  Kitchen placements get seeded jitter in position and yaw
that keeps clear of their neighbours (sim/clutter.py, which also builds the distractors).
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.pb_client import connect_direct
from breakfast_cli.house.catalog import Catalog
from breakfast_cli.house.geometry import table_boxes, wall_boxes
from breakfast_cli.house.scene import Scene, Table
from breakfast_cli.world.clutter import LayoutJitter, add_distractors
from breakfast_cli.world.objects import Part, create_object_body, create_parts_body

TIME_STEP = 1.0 / 240.0
GRAVITY = -9.81
JITTER_XY = 0.012  # m, uniform +- on kitchen placements
JITTER_YAW = 0.35  # rad, uniform +-
SLOT_JITTER_XY = 0.008  # the user's hand is not exact either
PARK_Z = -20.0  # far below the floor: out of the house and out of every view
TABLE_RGBA = (0.62, 0.47, 0.32, 1.0)
FLOOR_RGBA = (0.55, 0.55, 0.57, 1.0)
WALL_RGBA = (0.88, 0.87, 0.84, 1.0)
OBSTACLE_RGBA = (0.25, 0.28, 0.45, 1.0)


@dataclass
class World:
    client: int
    scene: Scene
    catalog: Catalog
    bodies: dict[str, int] = field(default_factory=dict)
    table_bodies: dict[str, int] = field(default_factory=dict)
    floor: int = -1
    walls: list[int] = field(default_factory=list)
    distractors: dict[str, int] = field(default_factory=dict)
    obstacles: dict[str, int] = field(default_factory=dict)  # the scene's floor obstacles (bag, chair)

    # -- queries -------------------------------------------------------------------------
    def table(self, name: str) -> Table:
        if name not in self.scene.tables:
            raise BreakfastError(f"unknown table '{name}' (tables: {', '.join(self.scene.tables)})")
        return self.scene.tables[name]

    def table_top_z(self, name: str) -> float:
        return self.table(name).size[2]

    def object_pose(self, name: str):
        import pybullet as p

        body = self.bodies[name] if name in self.bodies else self.distractors[name]
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
        return tuple(pos), tuple(orn)

    def rest_pose(self, name: str, table: str, local_xy, yaw: float = 0.0):
        """(position, world yaw) of `name` resting upright at `local_xy` on `table`."""
        t = self.table(table)
        x, y = t.to_world(local_xy)
        z = t.size[2] + self.catalog.get(name).size[2] / 2
        return (x, y, z), t.yaw + yaw

    def set_object_pose(self, name: str, position, yaw: float = 0.0) -> None:
        import pybullet as p

        q = p.getQuaternionFromEuler((0.0, 0.0, yaw))
        p.resetBasePositionAndOrientation(self.bodies[name], list(position), q, physicsClientId=self.client)
        p.resetBaseVelocity(self.bodies[name], [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        p.changeDynamics(self.bodies[name], -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=self.client)

    def park(self, name: str) -> None:
        """Take an object out of the house (far below the floor, physics frozen)."""
        i = self.catalog.index(name)
        self.set_object_pose(name, (i * 1.0, 0.0, PARK_Z))
        import pybullet as p

        p.changeDynamics(self.bodies[name], -1, mass=0.0, physicsClientId=self.client)

    def unpark(self, name: str) -> None:
        import pybullet as p

        p.changeDynamics(self.bodies[name], -1, mass=self.catalog.get(name).mass, physicsClientId=self.client)

    def is_parked(self, name: str) -> bool:
        return self.object_pose(name)[0][2] < PARK_Z / 2

    def on_table(self, name: str, tolerance: float = 0.03):
        """The table whose top the object rests on (centre within the top, at rest height), or None."""
        (x, y, z), _ = self.object_pose(name)
        size = self.scene.distractors[name].size if name in self.distractors else self.catalog.get(name).size
        half_h = size[2] / 2
        for t in self.scene.tables.values():
            c, s = math.cos(-t.yaw), math.sin(-t.yaw)
            lx = c * (x - t.center[0]) - s * (y - t.center[1])
            ly = s * (x - t.center[0]) + c * (y - t.center[1])
            lowest = min(size) / 2  # lying on its side still counts
            if abs(lx) <= t.size[0] / 2 and abs(ly) <= t.size[1] / 2 and \
                    t.size[2] + lowest - tolerance <= z <= t.size[2] + max(half_h, lowest) + tolerance:
                return t.name
        return None

    # -- acting ----------------------------------------------------------------------------
    def keep_awake(self) -> None:
        """No sleeping bodies: a sleeping object acts as a static one against the robot's
        multibody (fingers froze on a set-down mug, an arm would not knock a sleeper over)."""
        import pybullet as p

        for b in self.bodies.values():
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=self.client)

    def sleep_far_from(self, robot: int):
        """Objects far from the robot may sleep, those near it are woken before it moves
        (breakfast_cli.world.sleep); returns the Sleeper for the robot's body to call."""
        from breakfast_cli.world.sleep import Sleeper

        return Sleeper(self.client, {**self.bodies, **self.distractors, **self.obstacles}, robot)

    def capture_dining(self, path, seed: int = 0) -> None:
        """A picture of the dining table from the far side, above it (for --captures): the
        robot, back at its approach pose, would otherwise stand between a head-height view
        and the table."""
        import cv2

        from breakfast_cli.body.camera import CameraPose
        from breakfast_cli.world.camera import render_rgbd

        dining = self.scene.dining
        ax, ay, _ = dining.approach
        cx, cy, top = dining.center[0], dining.center[1], dining.size[2]
        away = np.array([cx - ax, cy - ay])
        away /= np.linalg.norm(away) or 1.0
        eye = np.array([cx + 0.9 * away[0], cy + 0.9 * away[1], top + 0.85])
        target = np.array([cx, cy, top])
        pose = CameraPose.from_eye_forward_up(eye, target - eye, (0.0, 0.0, 1.0))
        frame = render_rgbd(self.client, pose, seed=seed, noise=False)
        path.parent.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(path), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))

    def step(self, seconds: float = 1.0) -> None:
        import pybullet as p

        for _ in range(max(1, int(round(seconds / TIME_STEP)))):
            p.stepSimulation(physicsClientId=self.client)

    def place_on_dining(self, items, rng=None, settle: float = 0.5) -> dict[str, int]:
        """The user places `items` on the dining slots (in slot order); returns {name: slot}."""
        items = list(items)
        dining = self.scene.dining
        for item in items:
            self.catalog.get(item)  # one-line error for an unknown name
            if item not in self.bodies:
                raise BreakfastError(f"'{item}' has no body in this world")
        if len(items) > len(dining.slots):
            raise BreakfastError(
                f"{len(items)} objects do not fit the dining table's {len(dining.slots)} place slots")
        rng = rng if rng is not None else np.random.default_rng(0)
        placed = {}
        for slot, item in enumerate(_slot_order(self.catalog, items, dining)):
            sx, sy = dining.slots[slot]
            dx, dy = rng.uniform(-SLOT_JITTER_XY, SLOT_JITTER_XY, 2)
            pos, yaw = self.rest_pose(item, dining.name, (sx + dx, sy + dy), rng.uniform(-0.3, 0.3))
            self.unpark(item)
            self.set_object_pose(item, (pos[0], pos[1], pos[2] + 0.002), yaw)
            placed[item] = slot
        if settle:
            self.step(settle)
        return placed


def _slot_order(catalog: Catalog, items, table: Table):
    """Big flat things (plate, bowl) first so they get slots; the rest in the given order."""
    return sorted(items, key=lambda n: -catalog.get(n).size[0] * catalog.get(n).size[1] if
                  catalog.get(n).size[2] < 0.07 and catalog.get(n).size[0] > 0.12 else 0.0)


def _table_parts(t: Table) -> list[Part]:
    return [Part("box", half, centre) for half, centre in table_boxes(t)]


def build_world(scene: Scene, catalog: Catalog, seed: int, client_id: int, settle: float = 0.0) -> World:
    """Build the household on `client_id`: floor, walls, tables, every scene object and
    distractor on its table."""
    import pybullet as p

    missing = [n for n in scene.objects if n not in catalog]
    if missing:
        raise BreakfastError(f"{scene.source}: objects not in the catalog: {', '.join(missing)}")
    p.setGravity(0, 0, GRAVITY, physicsClientId=client_id)
    p.setTimeStep(TIME_STEP, physicsClientId=client_id)
    world = World(client_id, scene, catalog)
    rx, ry = scene.room
    world.floor = create_parts_body([Part("box", (rx / 2 + 1, ry / 2 + 1, 0.05), (0.0, 0.0, -0.05))],
                                    client_id, 0.0, FLOOR_RGBA, (0, 0, 0))
    for half, (cx, cy, cz) in wall_boxes(scene):
        world.walls.append(create_parts_body([Part("box", half, (0, 0, cz))], client_id, 0.0, WALL_RGBA, (cx, cy, 0)))
    for t in scene.tables.values():
        world.table_bodies[t.name] = create_parts_body(_table_parts(t), client_id, 0.0, TABLE_RGBA,
                                                       (t.center[0], t.center[1], 0.0), t.yaw)
    rng = np.random.default_rng(seed)
    jitter = LayoutJitter(scene, catalog)
    for obj in catalog.objects:
        place = scene.objects.get(obj.name)
        if place is None:  # an object the scene does not place starts out of the house
            world.bodies[obj.name] = create_object_body(obj, client_id, (0, 0, PARK_Z))
            world.park(obj.name)
            continue
        at, yaw = jitter.draw(obj.name, rng, JITTER_XY, JITTER_YAW)
        pos, wyaw = world.rest_pose(obj.name, place.table, at, yaw)
        world.bodies[obj.name] = create_object_body(obj, client_id, (pos[0], pos[1], pos[2] + 0.001), wyaw)
    add_distractors(world, jitter, seed, JITTER_XY, JITTER_YAW)
    for o in scene.floor_obstacles.values():  # on the floor, free to be pushed (never by the robot, we hope)
        sx, sy, sz = o.size
        part = Part("box", (sx / 2, sy / 2, sz / 2)) if o.shape == "box" else Part("cylinder", (sx / 2, sz))
        world.obstacles[o.name] = create_parts_body([part], client_id, o.mass, OBSTACLE_RGBA,
                                                    (o.at[0], o.at[1], sz / 2 + 0.001), o.at[2])
    if settle:
        world.step(settle)
    return world


@contextlib.contextmanager
def open_world(scene: Scene | None = None, catalog: Catalog | None = None, seed: int = 0, settle: float = 0.25):
    """Connect a DIRECT PyBullet client, build the household, yield the World, disconnect."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene

    catalog = catalog or load_catalog()
    scene = scene or load_scene(catalog=catalog)
    client = connect_direct()
    try:
        yield build_world(scene, catalog, seed, client, settle=settle)
    finally:
        import pybullet as p

        p.disconnect(physicsClientId=client)
