"""Collision and visual models generated from catalog entries (ravens-style parametric templates).

`object_parts(obj)` turns a catalog entry into a list of primitive `Part`s in the object's
own frame (origin at the centre of its bounding box, z up), as plain data: no pybullet.
`create_object_body(obj, client_id, ...)` builds one rigid body from those parts.

Shapes:
  box              one box of the catalog extents (milk carton, cereal box, cutlery blades)
  cylinder         one upright cylinder (jars, tins, the plate as a flat disc)
  sphere           one sphere (apple, orange)
  capsule          a capsule lying along x (banana)
  hollow_cylinder  an open-top container: a bottom disc and a ring of wall staves, so a
                   gripper meets real walls and things can sit inside (cup, bowl, mug, glass)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from breakfast_cli.house.catalog import CatalogObject

HOLLOW_STAVES = 14  # wall segments of a hollow container (pybullet allows at most 16 visual parts)
FRICTION = 0.7  # lateral friction of object surfaces
ROLLING_FRICTION = 0.002  # real fruit is not a perfect sphere: keeps it from rolling off forever


@dataclass(frozen=True)
class Part:
    """One primitive of an object model, in the object's frame."""

    geom: str  # box | cylinder | sphere | capsule
    dims: tuple[float, ...]  # box: half extents (3); cylinder/capsule: (radius, length); sphere: (radius,)
    pos: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0  # rotation about z
    pitch: float = 0.0  # rotation about y (lays a capsule along x)


def wall_thickness(obj: CatalogObject) -> float:
    """Wall thickness of a hollow container: 3-6 mm, scaled with its radius."""
    return min(0.006, max(0.003, 0.08 * obj.size[0] / 2))


def object_parts(obj: CatalogObject) -> list[Part]:
    sx, sy, sz = obj.size
    if obj.shape == "box":
        return [Part("box", (sx / 2, sy / 2, sz / 2))]
    if obj.shape == "cylinder":
        return [Part("cylinder", (min(sx, sy) / 2, sz))]
    if obj.shape == "sphere":
        return [Part("sphere", (min(sx, sy, sz) / 2,))]
    if obj.shape == "capsule":
        radius = min(sy, sz) / 2
        return [Part("capsule", (radius, max(sx - 2 * radius, 0.001)), pitch=math.pi / 2)]
    if obj.shape == "hollow_cylinder":
        radius = min(sx, sy) / 2
        t = wall_thickness(obj)
        bottom = t
        parts = [Part("cylinder", (radius, bottom), (0.0, 0.0, -sz / 2 + bottom / 2))]
        wall_h = sz - bottom
        chord = 2 * radius * math.tan(math.pi / HOLLOW_STAVES)  # staves meet at the outer rim
        zc = -sz / 2 + bottom + wall_h / 2
        for k in range(HOLLOW_STAVES):
            a = 2 * math.pi * k / HOLLOW_STAVES
            r = radius - t / 2
            parts.append(Part("box", (t / 2, chord / 2, wall_h / 2), (r * math.cos(a), r * math.sin(a), zc), yaw=a))
        return parts
    raise ValueError(f"no model template for shape '{obj.shape}' of '{obj.name}'")


def _quat(yaw: float, pitch: float = 0.0):
    # q = qz(yaw) * qy(pitch)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    return (-sy * sp, cy * sp, sy * cp, cy * cp)


def create_parts_body(parts, client_id: int, mass: float, rgba, position, yaw: float = 0.0,
                      friction: float = FRICTION, rolling_friction: float = 0.0, visual: int | None = None) -> int:
    """A single rigid body (static when mass == 0) from primitive parts (`visual`: a visual
    shape of its own instead of the parts' flat-coloured one, e.g. a textured mesh)."""
    import pybullet as p

    types = {"box": p.GEOM_BOX, "cylinder": p.GEOM_CYLINDER, "sphere": p.GEOM_SPHERE, "capsule": p.GEOM_CAPSULE}
    kw = dict(shapeTypes=[], halfExtents=[], radii=[], lengths=[])
    frames_p, frames_q = [], []
    for part in parts:
        kw["shapeTypes"].append(types[part.geom])
        kw["halfExtents"].append(list(part.dims) if part.geom == "box" else [0.0, 0.0, 0.0])
        kw["radii"].append(part.dims[0] if part.geom != "box" else 0.0)
        kw["lengths"].append(part.dims[1] if part.geom in ("cylinder", "capsule") else 0.0)
        frames_p.append(list(part.pos))
        frames_q.append(list(_quat(part.yaw, part.pitch)))
    col = p.createCollisionShapeArray(collisionFramePositions=frames_p, collisionFrameOrientations=frames_q,
                                      physicsClientId=client_id, **kw)
    vis = visual if visual is not None else p.createVisualShapeArray(
        visualFramePositions=frames_p, visualFrameOrientations=frames_q, rgbaColors=[list(rgba)] * len(parts),
        physicsClientId=client_id, **kw)
    if col < 0 or vis < 0:
        raise RuntimeError("pybullet refused a shape")
    body = p.createMultiBody(baseMass=mass, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                             basePosition=list(position), baseOrientation=list(_quat(yaw)),
                             physicsClientId=client_id)
    p.changeDynamics(body, -1, lateralFriction=friction, rollingFriction=rolling_friction,
                     spinningFriction=rolling_friction, physicsClientId=client_id)
    return body


def create_object_body(obj: CatalogObject, client_id: int, position, yaw: float = 0.0) -> int:
    """The body of a catalog object with its bounding-box centre at `position`."""
    rolling = ROLLING_FRICTION if obj.shape in ("sphere", "capsule") else 0.0
    if obj.label is None:
        return create_parts_body(object_parts(obj), client_id, obj.mass, (*obj.colour, 1.0), position, yaw,
                                 rolling_friction=rolling)
    import pybullet as p

    from breakfast_cli.world.textures import textured_visual

    vis, tex = textured_visual(obj, client_id)  # printed label: a UV-mapped mesh, same collision
    body = create_parts_body(object_parts(obj), client_id, obj.mass, (*obj.colour, 1.0), position, yaw,
                             rolling_friction=rolling, visual=vis)
    p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=client_id)
    return body
