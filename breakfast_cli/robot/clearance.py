"""The arm against the robot's obstacle map, and grasps chosen for where there is room.

The arm's links are sampled as points inside their collision shapes (read from the robot's
own URDF: it knows its design), every SPACING; a configuration collides with the map when
one of those points, placed by forward kinematics on the self-model, falls in an obstacle
voxel grown by the map's clearance (breakfast_cli.robot.occupancy.INFLATE).  A held object's
volume hangs from the TCP the same way.

Grasp candidates for a top-down grasp: each pair of a box's faces the open hand spans, a
round object's closing directions every 30 degrees, each fully open, then the same grasps
with the pre-grasp opening sized to the object (pregrasp_opening: its width across the
fingers plus OPENING_MARGIN a side, within the gripper's stroke) where that is narrower; each
is scored by the obstacle voxels
inside the volumes its fingers and palm sweep from the pre-grasp down to the grasp.  The
robot takes the first free one in order of preference (least wrist twist first) and says so
when none is free.

    arm = ArmVolume(robot)                        # once per robot
    hit = map_collision_fn(robot, omap, arm, held=None)   # conf -> bool (sets the arm: use
                                                  # inside robot.saved_state())
    cands = grasp_candidates(obj, xyz, yaw, table_z, base_yaw)   # [GraspPlan], preferred first
    blocked = grasp_obstruction(omap, g)          # obstacle voxels in the fingers' sweep
    axis = grasp_axis(g)                          # "lateral" | "forward" | "diagonal"
"""

from __future__ import annotations

import copy
import math
import xml.etree.ElementTree as ET

import numpy as np

from breakfast_cli.body.spec import GRIPPER_MAX, URDF
from breakfast_cli.robot.grasp_plan import _wrap, closing_width, plan_grasp

SPACING = 0.015  # m between sample points in a link's volume (the map grows obstacles by 1 cm)
ROUND_STEP = math.radians(30)  # closing directions tried for a round object
FINGER_HALF = (0.006, 0.02)  # a finger's half thickness (across the closing axis) and half width
SWEEP_PAD = 0.004  # m round the fingers' and palm's volumes when a grasp's sweep is checked
ROOM_PAD = 0.02  # m round them when free grasps are ranked by the room they leave
PALM_HALF = (0.075, 0.025, 0.025)  # gripper_link: half along the closing axis, across, up
PAD_ABOVE_TCP = 0.035
PAD_BELOW_TCP = 0.025
PALM_ABOVE_TCP = 0.035  # the palm's lower face is this far above the TCP
# m a side between the object and each finger of a narrower pre-grasp: the close look's p95
# position error at 640x480 (1.1 cm, docs/perception.md's `perception eval`).  A narrower
# opening is a fallback for where a fully open hand has no room: it leaves less slack for an
# error in the estimate, and a finger that still meets the object on the way down stops the
# descent (robot.pushed_open_fingers), as with a full opening.
OPENING_MARGIN = 0.01


def pregrasp_opening(obj, g) -> float:
    """The gap to open the fingers to before grasp `g` comes down: the object's width across
    the fingers plus OPENING_MARGIN a side, at most the stroke; fully open for a box whose yaw
    it does not know (its width across the fingers is then anything up to its diagonal)."""
    stroke = 2 * GRIPPER_MAX
    if obj.shape == "box" and getattr(g, "yaw_known", True) is False:
        return stroke
    return min(stroke, g.width + 2 * OPENING_MARGIN)


def _rpy_matrix(r, p_, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p_), math.sin(p_), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _grid(lo, hi, step):
    axes = [np.linspace(a, b, max(2, int(math.ceil((b - a) / step)) + 1)) for a, b in zip(lo, hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)


def shape_points(kind: str, dims, step: float = SPACING) -> np.ndarray:
    """Points filling a box (dims = full sizes), a cylinder along z (radius, length) or a sphere."""
    if kind == "box":
        h = np.asarray(dims, float) / 2
        return _grid(-h, h, step)
    if kind == "cylinder":
        r, length = dims
        pts = _grid((-r, -r, -length / 2), (r, r, length / 2), step)
        return pts[np.hypot(pts[:, 0], pts[:, 1]) <= r + 1e-9]
    r = dims[0]
    pts = _grid((-r, -r, -r), (r, r, r), step)
    return pts[np.linalg.norm(pts, axis=1) <= r + 1e-9]


def urdf_collision_points(link_names, urdf=URDF, step: float = SPACING) -> dict[str, np.ndarray]:
    """Sample points of each named link's collision shapes, in that link's frame."""
    root = ET.parse(str(urdf)).getroot()
    out = {}
    for link in root.findall("link"):
        name = link.get("name")
        if name not in link_names:
            continue
        pts = []
        for col in link.findall("collision"):
            o = col.find("origin")
            xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
            rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
            geo = col.find("geometry")
            if geo.find("box") is not None:
                local = shape_points("box", [float(v) for v in geo.find("box").get("size").split()], step)
            elif geo.find("cylinder") is not None:
                c = geo.find("cylinder")
                local = shape_points("cylinder", (float(c.get("radius")), float(c.get("length"))), step)
            elif geo.find("sphere") is not None:
                local = shape_points("sphere", (float(geo.find("sphere").get("radius")),), step)
            else:
                continue
            pts.append(local @ _rpy_matrix(*rpy).T + np.asarray(xyz))
        if pts:
            out[name] = np.concatenate(pts)
    return out


class ArmVolume:
    """The arm's (and a held object's) volume as points, placed by the self-model's kinematics."""

    LINKS = ("elbow_flex_link", "forearm_roll_link", "wrist_flex_link", "wrist_roll_link", "gripper_link",
             "l_finger_link", "r_finger_link")  # the links that come down near a table top

    HAND = ("gripper_link", "l_finger_link", "r_finger_link")

    def __init__(self, robot, links=LINKS):
        self.robot = robot
        pts = urdf_collision_points(set(links))
        self.links = [(robot.links[n], pts[n]) for n in links if n in pts]

    def without_hand(self) -> "ArmVolume":
        """The same arm without the palm and fingers (whose sweep a grasp checks on its own)."""
        return ArmVolume(self.robot, tuple(n for n in self.LINKS if n not in self.HAND))

    def points(self) -> np.ndarray:
        """World points of the arm's volume as the self-model stands now."""
        import pybullet as p

        states = p.getLinkStates(self.robot.body, [li for li, _ in self.links], computeForwardKinematics=True,
                                 physicsClientId=self.robot.client)
        out = []
        for (li, local), st in zip(self.links, states):
            r = np.array(p.getMatrixFromQuaternion(st[5])).reshape(3, 3)
            out.append(local @ r.T + np.asarray(st[4]))
        return np.concatenate(out)


def held_points(obj, held, margin: float) -> np.ndarray:
    """A held object's proxy (breakfast_cli.robot.grasping.held_proxy: shape, pos, quat in the
    TCP frame) as points in the TCP frame, `margin` larger all round."""
    import pybullet as p

    _, pos, quat = held
    sx, sy, sz = obj.size
    if obj.shape == "box":
        local = shape_points("box", (sx + 2 * margin, sy + 2 * margin, sz + 2 * margin))
    elif obj.shape == "sphere":
        local = shape_points("sphere", (min(obj.size) / 2 + margin,))
    else:
        local = shape_points("cylinder", (min(sx, sy) / 2 + margin, sz + 2 * margin))
    r = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    return local @ r.T + np.asarray(pos)


def map_collision_fn(robot, omap, arm: ArmVolume, held_local: np.ndarray | None = None, inflated: bool = True,
                     tolerance: int = 0):
    """conf -> True when the arm (or the held object's points, TCP frame) lies in an obstacle
    (grown by the map's clearance, or as seen: a straight descent checked like a grasp's sweep,
    where `tolerance` points may graze a voxel: the map's resolution)."""
    import pybullet as p

    def collides(q) -> bool:
        robot.set_arm_conf(q)
        pts = arm.points()
        if held_local is not None:
            tp, tq = robot.tcp_pose()
            r = np.array(p.getMatrixFromQuaternion(tq)).reshape(3, 3)
            pts = np.concatenate([pts, held_local @ r.T + np.asarray(tp)])
        return int(omap.hits(pts, inflated).sum()) > tolerance

    return collides


def either(*fns):
    """conf -> True when any of the collision callables says so (cheapest first)."""
    return lambda q: any(f(q) for f in fns)


# -- grasp candidates -------------------------------------------------------------------------
def grasp_candidates(obj, xyz, yaw, table_z: float, base_yaw: float) -> list:
    """Top-down grasps of a perceived object, the usual one first, then the others by wrist
    twist: a box's other pair of faces when the open hand spans it, a round object's closing
    directions every ROUND_STEP."""
    first = plan_grasp(obj, xyz, yaw, table_z, base_yaw)
    out = [first]
    span = 2 * GRIPPER_MAX - 0.015  # the widest side the open fingers close on with room to spare
    if obj.shape == "box":
        if yaw is not None and abs(obj.size[0] - obj.size[1]) <= 0.01 or max(obj.size[:2]) <= span:
            alts = [first.psi + math.pi / 2]  # the other pair of faces
        else:
            alts = []
    else:
        alts = [first.psi + k * ROUND_STEP for k in (1, -1, 2, -2, 3)]
    for psi in alts:
        g = plan_grasp(obj, xyz, yaw, table_z, base_yaw)
        g.psi = _keep_untwisted(_wrap(psi), base_yaw)
        if obj.shape == "box":
            phi = g.psi + math.pi / 2  # the closing direction
            g.width = _box_width(obj, yaw, phi, base_yaw)
        out.append(g)
    # fully open first (the most slack for an error in the estimate), then the same grasps
    # with the opening sized to the object, where that is narrower than the stroke
    narrow = []
    for g in out:
        g.yaw_known = yaw is not None or obj.shape != "box"
        g.opening = 2 * GRIPPER_MAX
        w = pregrasp_opening(obj, g)
        if w < 2 * GRIPPER_MAX - 1e-6:
            n = copy.copy(g)
            n.opening = w
            narrow.append(n)
    return out + narrow


def _keep_untwisted(psi: float, base_yaw: float) -> float:
    while _wrap(psi - base_yaw) > math.pi / 2:
        psi -= math.pi
    while _wrap(psi - base_yaw) < -math.pi / 2:
        psi += math.pi
    return psi


def _box_width(obj, yaw, phi: float, base_yaw: float) -> float:
    ref = yaw if yaw is not None else base_yaw
    return closing_width(obj, phi - ref)


def grasp_obstruction(omap, g, pad: float | None = None) -> int:
    """Obstacle voxels (as seen, not grown) inside the volumes the open fingers and the palm,
    SWEEP_PAD (or `pad`) larger, sweep on the way from the pre-grasp pose straight down to the
    grasp."""
    pad = SWEEP_PAD if pad is None else pad
    x, y, z = g.grasp
    top = g.pregrasp[2]
    phi = g.psi + math.pi / 2  # closing direction
    cx, cy = math.cos(phi), math.sin(phi)
    n = 0
    # each finger: from its tip at the grasp to its top at the pre-grasp
    lo, hi = z - PAD_BELOW_TCP, top + PAD_ABOVE_TCP
    half_open = (g.opening if getattr(g, "opening", None) is not None else 2 * GRIPPER_MAX) / 2
    for side in (1, -1):
        off = half_open + FINGER_HALF[0]
        centre = (x + side * off * cx, y + side * off * cy, (lo + hi) / 2)
        n += omap.count_in_box(centre, (FINGER_HALF[0] + pad, FINGER_HALF[1] + pad, (hi - lo) / 2), phi,
                               inflated=False)
    # the palm, from just above the grasp up to the pre-grasp
    plo, phi_z = z + PALM_ABOVE_TCP, top + PALM_ABOVE_TCP + 2 * PALM_HALF[2]
    n += omap.count_in_box((x, y, (plo + phi_z) / 2), (PALM_HALF[0] + pad, PALM_HALF[1] + pad,
                                                       (phi_z - plo) / 2), phi, inflated=False)
    return n


def grasp_axis(g) -> str:
    """The closing direction relative to the robot: across it, along its heading, or between."""
    rel = abs(_wrap(g.psi - g.base_yaw))  # 0: fingers close across the robot's lateral axis
    rel = min(rel, math.pi - rel)
    if rel < math.radians(20):
        return "lateral"
    if rel > math.radians(70):
        return "forward"
    return "diagonal"
