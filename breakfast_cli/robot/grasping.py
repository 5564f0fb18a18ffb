"""Pick and place from PERCEIVED poses: grasp poses, IK, collision-checked arm motion, verify.

Nothing here reads an object's true pose: a pick starts from where perception saw the
object (a world xyz of its centre and, for boxes, a yaw estimated from the depth points),
the catalog's size and shape, and the robot's map (static table and wall bodies).  Other
perceived objects become collision proxies in a `PlanningScene`.

    ps = PlanningScene(client_id, static_bodies=[table ids..., wall ids...])
    ps.add("cup", obj, xyz)                  # a perceived object as a collision proxy (its
                                             # bounding cylinder: its yaw is not known)
    grasp = plan_grasp(obj, xyz, yaw, table_z, base_yaw) -> GraspPlan (TCP poses)
    result = pick(robot, ps, obj, xyz, yaw, table_z, rng, label=None, on_closed=None)
             -> PickResult(ok, reason, grasp, width)
    result = place(robot, ps, obj, grasp, target_xy, table_z, rng) -> PlaceResult(ok, reason)
    estimate_yaw(points_xyz) -> float | None # a box's long-axis yaw from its top-face points (PCA)
    estimate_square_yaw(points_xyz)          # a square box's face yaw, modulo 90 degrees
    arm_collision_fn(robot, ps, held=None, ignore=()) -> conf -> bool
    held_proxy(ps, obj, grasp) -> (shape, pos, quat)   # the held object as the grasp believes it
    retreat(robot, ps, rng)                  # arm back to the driving posture, collision-checked

Arm motions are planned by planning/motion.py (straight line if free, else RRT-Connect, then
shortcuts) on collision callables built here: arm links against the map's static bodies and
the perceived-object proxies, elbow-to-wrist against the robot's own body and head, and the
held object's proxy (with HELD_MARGIN) against all of them.

Top-down grasps: the gripper points down, the fingers close across the object's narrow
horizontal axis, the pads meet the object's upper part (or its equator for a sphere) and
never go lower than FINGER_CLEARANCE above the table top.  Verification is by touch and
proprioception only: both finger pads in contact and the fingers stopped apart.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from breakfast_cli.body.spec import CARRY, GRIPPER_MAX, TUCK
from breakfast_cli.house.catalog import CatalogObject
from breakfast_cli.planning.motion import box_sampler, euclidean, interpolate_extend, plan_motion
from breakfast_cli.robot.grasp_plan import LIFT_UP, GraspPlan, _wrap, plan_grasp
from breakfast_cli.robot.robot import Robot

PAD_ABOVE_TCP = 0.035  # the palm's face is this far above the TCP when pointing down
PLACE_DROP = 0.0  # set the object down on the table top before letting go (a hanging object
#                   let go can be dragged by the finger that breaks contact last)
COLLISION_MARGIN = 0.004
PROXY_PAD = 0.008  # perceived objects' proxies are this much wider than their bounding cylinder
HELD_MARGIN = 0.025  # a held object keeps this much farther from everything (it may sit askew)
LIFT_CLEAR = 0.04  # lift until the held object's bottom clears the tallest neighbour by this
EXTEND_RESOLUTION = 0.03  # rad between collision checks along an arm path
MIN_HELD_WIDTH = 0.006
RELEASE_TRIES = 4  # fingers nearer than this are shut on nothing


def topdown_quat(psi: float):
    """TCP orientation pointing straight down, fingers closing along (-sin psi, cos psi)."""
    import pybullet as p

    return p.getQuaternionFromEuler((0.0, math.pi / 2, psi))



@dataclass
class Proxy:
    label: str
    shape: int
    pos: tuple
    quat: tuple
    size: tuple


def _shape_for(obj: CatalogObject, client: int, pad: float = 0.0):
    import pybullet as p

    sx, sy, sz = obj.size
    if obj.shape in ("cylinder", "hollow_cylinder"):
        return p.createCollisionShape(p.GEOM_CYLINDER, radius=min(sx, sy) / 2 + pad, height=sz + 2 * pad,
                                      physicsClientId=client)
    if obj.shape == "sphere":
        return p.createCollisionShape(p.GEOM_SPHERE, radius=min(obj.size) / 2 + pad, physicsClientId=client)
    return p.createCollisionShape(p.GEOM_BOX, halfExtents=[sx / 2 + pad, sy / 2 + pad, sz / 2 + pad],
                                  physicsClientId=client)


class PlanningScene:
    """What the robot believes is around it: its map's static bodies and perceived objects."""

    def __init__(self, client_id: int, static_bodies=()):
        self.client = client_id
        self.static = list(static_bodies)
        self.proxies: dict[str, Proxy] = {}
        self._shapes: dict[tuple, int] = {}

    def shape(self, obj: CatalogObject) -> int:
        key = (obj.shape, obj.size)
        if key not in self._shapes:
            self._shapes[key] = _shape_for(obj, self.client)
        return self._shapes[key]

    def bound(self, obj: CatalogObject) -> int:
        """An upright cylinder around the object whatever its yaw (for objects seen or set
        down, whose yaw the robot does not know), PROXY_PAD wider."""
        import pybullet as p

        key = ("bound", obj.shape, obj.size)
        if key not in self._shapes:
            sx, sy, sz = obj.size
            r = (min(sx, sy) / 2 if obj.shape != "box" else math.hypot(sx, sy) / 2) + PROXY_PAD
            self._shapes[key] = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=sz + PROXY_PAD,
                                                       physicsClientId=self.client)
        return self._shapes[key]

    def add(self, label: str, obj: CatalogObject, xyz) -> None:
        """A perceived (or set-down) object as a collision proxy: its bounding cylinder."""
        self.proxies[label] = Proxy(label, self.bound(obj), tuple(xyz), (0.0, 0.0, 0.0, 1.0), obj.size)

    def remove(self, label: str) -> None:
        self.proxies.pop(label, None)


ARM_LINK_NAMES = ("shoulder_pan_link", "shoulder_lift_link", "upperarm_roll_link", "elbow_flex_link",
                  "forearm_roll_link", "wrist_flex_link", "wrist_roll_link", "gripper_link", "l_finger_link",
                  "r_finger_link")
SELF_PAIRS_BODY = ("base_link", "torso_lift_link", "head_pan_link", "head_tilt_link")


def arm_collision_fn(robot: Robot, ps: PlanningScene, held=None, ignore=(), margin: float = COLLISION_MARGIN,
                     held_margin: float = HELD_MARGIN):
    """conf -> True when the arm (and the held object's proxy) would collide.

    Sets the arm joints: call it inside `robot.saved_state()`.  `held` = (shape, pos, quat)
    of the held object in the TCP frame; `ignore` = proxy labels not to check (the target).
    """
    import pybullet as p

    c = robot.client
    body = robot.body
    arm_links = [robot.links[n] for n in ARM_LINK_NAMES]
    far_links = arm_links[3:]  # elbow onward can fold onto the body
    body_links = [robot.links[n] for n in SELF_PAIRS_BODY]
    bx, by, _ = robot.base_pose()
    static = [b for b in ps.static if _near(c, b, bx, by)]
    proxies = [pr for pr in ps.proxies.values() if pr.label not in ignore
               and math.hypot(pr.pos[0] - bx, pr.pos[1] - by) < 1.6]

    arm_set, body_set = set(arm_links), set(body_links)

    # Against the map and the proxies, one query per body (each point comes back tagged with
    # the robot link it belongs to) instead of one per arm link: the same decisions
    # (tests/test_collision_batch.py), fewer calls (bench/bench_collision.py).
    def collides(q) -> bool:
        robot.set_arm_conf(q)
        for b in static:
            for pt in p.getClosestPoints(body, b, margin, physicsClientId=c):
                if pt[3] in arm_set:
                    return True
        for pr in proxies:
            for pt in p.getClosestPoints(body, -1, margin, collisionShapeB=pr.shape, collisionShapePositionB=pr.pos,
                                         collisionShapeOrientationB=pr.quat, physicsClientId=c):
                if pt[3] in arm_set:
                    return True
        # per link pair (a whole-body self query costs far more), and only for pairs whose
        # boxes overlap: boxes apart means the links are apart, so no point would come back
        far_boxes = [p.getAABB(body, ln, physicsClientId=c) for ln in far_links]
        body_boxes = [p.getAABB(body, bl, physicsClientId=c) for bl in body_links]
        for ln, (alo, ahi) in zip(far_links, far_boxes):
            for bl, (blo, bhi) in zip(body_links, body_boxes):
                if any(alo[k] > bhi[k] or blo[k] > ahi[k] for k in range(3)):
                    continue
                if p.getClosestPoints(body, body, 0.0, linkIndexA=ln, linkIndexB=bl, physicsClientId=c):
                    return True
        if held is not None:
            shape, hp, hq = held
            tp, tq = robot.tcp_pose()
            wp, wq = p.multiplyTransforms(tp, tq, hp, hq)
            if wp[2] < 0.05:
                return True
            for b in static:
                if p.getClosestPoints(b, -1, held_margin, collisionShapeB=shape, collisionShapePositionB=wp,
                                      collisionShapeOrientationB=wq, physicsClientId=c):
                    return True
            for pt in p.getClosestPoints(body, -1, margin, collisionShapeB=shape, collisionShapePositionB=wp,
                                         collisionShapeOrientationB=wq, physicsClientId=c):
                if pt[3] in body_set:
                    return True
            for pr in proxies:
                if p.getClosestPoints(-1, -1, held_margin, collisionShapeA=pr.shape, collisionShapePositionA=pr.pos,
                                      collisionShapeOrientationA=pr.quat, collisionShapeB=shape,
                                      collisionShapePositionB=wp, collisionShapeOrientationB=wq,
                                      physicsClientId=c):
                    return True
        return False

    return collides


def _near(client, body, x, y, radius=2.2) -> bool:
    import pybullet as p

    lo, hi = p.getAABB(body, physicsClientId=client)
    dx = max(lo[0] - x, 0.0, x - hi[0])
    dy = max(lo[1] - y, 0.0, y - hi[1])
    return math.hypot(dx, dy) < radius


def _top_face_xy(points):
    """The horizontal coordinates (about their mean) of the points within 12 mm of the highest,
    an object's top face; None when too few are seen to tell a direction."""
    pts = np.asarray(points, float)
    if len(pts) < 20:
        return None
    top = pts[pts[:, 2] > pts[:, 2].max() - 0.012]
    if len(top) < 15:
        return None
    return top[:, :2] - top[:, :2].mean(axis=0)


def estimate_yaw(points) -> float | None:
    """Yaw of a box-like object's long horizontal axis from its top-face points (PCA), or None."""
    xy = _top_face_xy(points)
    if xy is None:
        return None
    cov = xy.T @ xy / len(xy)
    w, v = np.linalg.eigh(cov)
    if w[1] < 1.3 * w[0]:  # too round to tell
        return None
    major = v[:, 1]
    return float(math.atan2(major[1], major[0]))


def estimate_square_yaw(points) -> float | None:
    """Yaw of a square-footprint box's faces, modulo 90 degrees, from its top-face points: the
    rotation whose bounding rectangle (2nd-98th percentile, so stray depth pixels do not count)
    is smallest, in [0, pi/2); None when too few points are seen."""
    xy = _top_face_xy(points)
    if xy is None:
        return None
    th = np.radians(np.arange(0.0, 90.0, 1.0))
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    u, v = c * xy[:, 0] + s * xy[:, 1], -s * xy[:, 0] + c * xy[:, 1]  # [angles, points]
    lo_u, hi_u = np.percentile(u, [2, 98], axis=1)
    lo_v, hi_v = np.percentile(v, [2, 98], axis=1)
    area = (hi_u - lo_u) * (hi_v - lo_v)
    return float(th[int(np.argmin(area))])



@dataclass
class PickResult:
    ok: bool
    reason: str = ""
    grasp: GraspPlan | None = None
    width: float = 0.0
    sim_seconds: float = 0.0


@dataclass
class PlaceResult:
    ok: bool
    reason: str = ""
    sim_seconds: float = 0.0


def _arm_sampler(robot: Robot, rng):
    lows = [lo for lo, _ in robot.arm_limits()]
    highs = [hi for _, hi in robot.arm_limits()]
    return box_sampler(lows, highs, rng)


# The iteration cap decides when planning gives up, so a seed gives the same outcome on a
# busy machine as on an idle one; the wall-time cap is only a safety net far above it.
ARM_PLAN_ITERATIONS = 1500
ARM_PLAN_SAFETY_SECONDS = 20.0


def plan_arm(robot: Robot, goal, collision_fn, rng, max_time: float = ARM_PLAN_SAFETY_SECONDS):
    with robot.saved_state():
        path = plan_motion(robot.arm_conf(), goal, _arm_sampler(robot, rng), euclidean,
                           interpolate_extend(EXTEND_RESOLUTION), collision_fn, rng=rng, max_iterations=ARM_PLAN_ITERATIONS,
                           max_time=max_time)
    return path


def cartesian_path(robot: Robot, start_pos, end_pos, quat, step: float = 0.025, rng=None):
    """IK waypoints along a straight TCP line (each seeded from the last), or None."""
    n = max(1, int(math.ceil(euclidean(start_pos, end_pos) / step)))
    out = []
    with robot.saved_state():
        for i in range(1, n + 1):
            t = i / n
            pos = tuple(a + (b - a) * t for a, b in zip(start_pos, end_pos))
            q = robot.ik(pos, quat, seeds=1, rng=rng)
            if q is None:
                return None
            if out and max(abs(a - b) for a, b in zip(q, out[-1])) > 0.6:
                return None  # IK jumped to another branch: not a straight line
            out.append(q)
            robot.set_arm_conf(q)
    return out


def _ik_reachable(robot: Robot, pos, quat, collision_fn, rng, tries: int = 6):
    """A collision-free IK solution for a TCP pose, or None."""
    with robot.saved_state():
        for k in range(tries):
            q = robot.ik(pos, quat, seeds=2 if k == 0 else 3, rng=rng, from_rest=(k == 0))
            if q is not None and not collision_fn(q):
                return q
    return None


def pick(robot: Robot, ps: PlanningScene, obj: CatalogObject, xyz, yaw, table_z: float, rng,
         label: str | None = None, on_closed=None, omap=None, arm=None) -> PickResult:
    """Approach from above, descend, close, lift, verify by touch; arm ends in CARRY.

    `yaw`: perceived direction of a box's long horizontal axis (None: unknown or round).
    `on_closed()`: called right after the fingers close (the executor's scorer looks then).
    `omap` (breakfast_cli.robot.occupancy.ObstacleMap) and `arm` (clearance.ArmVolume): the
    robot's obstacle map; with it, the grasp is the first candidate whose fingers' sweep is
    free in the map and that the arm reaches without entering it (clearance.py).
    """
    t0 = robot.sim_time
    label = label or obj.name
    bx, by, byaw = robot.base_pose()
    free = arm_collision_fn(robot, ps, ignore=(label,))
    if omap is not None:
        from breakfast_cli.robot.clearance import ArmVolume, grasp_candidates

        cands = grasp_candidates(obj, xyz, yaw, table_z, byaw)
        # the wrist and forearm against the map on the way down (the hand's sweep is checked
        # per candidate, with the map's resolution as tolerance)
        in_map = _with_map(robot, lambda q: False, omap, (arm or ArmVolume(robot)).without_hand(), inflated=False,
                           tolerance=SWEEP_TOLERANCE)
        free = _with_map(robot, free, omap, arm)
    else:
        cands = [plan_grasp(obj, xyz, yaw, table_z, byaw)]
    g = q_pre = down = None
    why = "no collision-free IK for the pre-grasp pose"
    blocked = 0
    if omap is not None:
        free_cands, blocked = free_grasps(omap, cands)
        n_cands = len(cands)
        cands = free_cands or cands[:1]
    for cand in cands:
        if omap is not None and blocked == n_cands:
            break
        quat = topdown_quat(cand.psi)
        with robot.saved_state():
            q = _ik_reachable(robot, cand.pregrasp, quat, free, rng)
        if q is None:
            continue
        with robot.saved_state():
            robot.set_arm_conf(q)
            d = cartesian_path(robot, cand.pregrasp, cand.grasp, quat, rng=rng)
            if d is not None and omap is not None and any(in_map(c) for c in d):
                d = None  # the straight descent runs into something the map holds
        if d is None:
            why = "no straight descent to the grasp"
            continue
        g, q_pre, down = cand, q, d
        break
    if g is None:
        if omap is not None and blocked == n_cands:
            why = f"no collision-free grasp of the {label}: its fingers would hit what stands beside it"
        elif omap is not None:
            why = f"no collision-free grasp of the {label} ({why[0].lower() + why[1:]})"
        return PickResult(False, why, cands[0], sim_seconds=robot.sim_time - t0)
    quat = topdown_quat(g.psi)
    path = plan_arm(robot, q_pre, free, rng)
    if path is None:
        return PickResult(False, "no arm path to the pre-grasp pose", g, sim_seconds=robot.sim_time - t0)
    robot.open_gripper(width=g.opening)  # sized to the object (clearance.pregrasp_opening)
    if not robot.move_arm(path):
        return PickResult(False, "arm did not reach the pre-grasp pose", g, sim_seconds=robot.sim_time - t0)
    # the gripper's feedback on the way down: an open finger pushed off its opening (by a
    # neighbour, or the object itself when the estimate is off) stops the descent there
    touched = not robot.move_arm(down, speed=0.35, stop_if=robot.pushed_open_fingers)
    width = robot.close_gripper()
    if on_closed is not None:
        on_closed()
    robot.step(0.15)
    # lift straight up, until the object's bottom clears its perceived neighbours
    lift = lift_target(ps, obj, g, table_z, label)
    with robot.saved_state():
        up = cartesian_path(robot, robot.tcp_pose()[0], lift, quat, rng=rng)
        if up is None:
            up = cartesian_path(robot, robot.tcp_pose()[0], g.lift, quat, rng=rng)
    if up is None:
        up = [q_pre]
    # the first centimetres straight and slow: a neighbour the object rubs against, or that
    # leans on it, is let go of rather than yanked along (and the gripper's feedback has
    # time to tell a slipping grasp); then up at the usual pace
    first = max(1, int(math.ceil(FIRST_LIFT_M / CARTESIAN_STEP)))
    robot.move_arm(up[:first], speed=FIRST_LIFT_SPEED)
    if up[first:]:
        robot.move_arm(up[first:], speed=0.3)
    robot.step(0.2)
    width = robot.gripper_width()
    if not robot.holding() or width < MIN_HELD_WIDTH:
        robot.open_gripper()
        why = "grasp not verified: the gripper closed on nothing"
        if touched:
            why += " (a finger touched something on the way down)"
        return PickResult(False, why, g, width, sim_seconds=robot.sim_time - t0)
    # to the carrying posture, with the object's proxy hanging from the hand
    held = held_proxy(ps, obj, g)
    carry_free = arm_collision_fn(robot, ps, held=held, ignore=(label,))
    if omap is not None:
        carry_free = _with_map(robot, carry_free, omap, arm, obj=obj, held=held)
    path = plan_arm(robot, CARRY, carry_free, rng)
    if path is None:
        path = [CARRY]  # nothing better: straight (servo-limited) motion
    robot.move_arm(path, speed=0.6)
    ps.remove(label)
    return PickResult(True, "", g, robot.gripper_width(), sim_seconds=robot.sim_time - t0)


FIRST_LIFT_M = 0.025  # m of the lift taken slowly (one Cartesian step)
FIRST_LIFT_SPEED = 0.1  # of the joints' velocity limits (the rest of the lift: 0.3)
CARTESIAN_STEP = 0.025  # cartesian_path's step
SWEEP_TOLERANCE = 2  # obstacle voxels a grasp's finger and palm sweep may graze (the map's resolution)


def free_grasps(omap, cands) -> tuple[list, int]:
    """(the candidates whose fingers' and palm's sweep is free in the map, in the order the
    pick tries them; how many are blocked).  Fully open before narrower (more slack for the
    estimate's error), then the freest, then the one with the most room round its fingers
    (the usual grasp on a tie); a voxel or two at the edge of a sweep (SWEEP_TOLERANCE) is
    within the map's 1 cm resolution."""
    from breakfast_cli.robot.clearance import ROOM_PAD, grasp_obstruction

    counts = [grasp_obstruction(omap, c) for c in cands]
    room = [grasp_obstruction(omap, c, ROOM_PAD) for c in cands]  # fewer: more room round the fingers
    full = [c.opening is None or c.opening >= 2 * GRIPPER_MAX - 1e-6 for c in cands]
    order = sorted(range(len(cands)), key=lambda i: (counts[i] > SWEEP_TOLERANCE, not full[i], counts[i], room[i], i))
    return [cands[i] for i in order if counts[i] <= SWEEP_TOLERANCE], sum(1 for c in counts if c > SWEEP_TOLERANCE)
MAP_HELD_MARGIN = 0.01  # a held object keeps this much farther from the obstacle map's voxels


def _with_map(robot: Robot, free, omap, arm, obj=None, held=None, inflated: bool = True, tolerance: int = 0):
    """`free` and the obstacle map together (the map first: it is the cheaper check).  When the
    arm stands in a mapped obstacle already (the hand still round what it just set down, seen
    before it was there), the map cannot say which way is out: `free` alone then."""
    from breakfast_cli.robot.clearance import ArmVolume, either, held_points, map_collision_fn

    if omap is None or not omap.any_obstacles():
        return free
    arm = arm or ArmVolume(robot)
    local = held_points(obj, held, MAP_HELD_MARGIN) if held is not None else None
    in_map = map_collision_fn(robot, omap, arm, local, inflated, tolerance)
    with robot.saved_state():
        if in_map(robot.arm_conf()):
            return free
    return either(in_map, free)


def lift_target(ps: PlanningScene, obj: CatalogObject, g: GraspPlan, table_z: float, label: str):
    """TCP position straight above the grasp, high enough to carry the object over its neighbours."""
    x, y, z = g.grasp
    tallest = table_z
    for pr in ps.proxies.values():
        if pr.label != label and math.hypot(pr.pos[0] - x, pr.pos[1] - y) < 0.6:
            tallest = max(tallest, pr.pos[2] + pr.size[2] / 2)
    bottom = z + g.tcp_to_center - obj.size[2] / 2  # world z of the object's bottom at the grasp
    need = tallest + LIFT_CLEAR - bottom
    return (x, y, z + min(max(LIFT_UP, need), 0.35))


def held_proxy(ps: PlanningScene, obj: CatalogObject, g: GraspPlan):
    """(shape, pos, quat) of the held object's proxy in the TCP frame, as the grasp believes it:
    upright, its centre `tcp_to_center` below the TCP, its narrow side across the fingers."""
    import pybullet as p

    phi = g.psi + math.pi / 2  # closing direction
    obj_yaw = phi if obj.size[0] <= obj.size[1] else phi - math.pi / 2
    centre = (g.grasp[0], g.grasp[1], g.grasp[2] + g.tcp_to_center)
    inv_p, inv_q = p.invertTransform(g.grasp, topdown_quat(g.psi))
    pos, quat = p.multiplyTransforms(inv_p, inv_q, centre, p.getQuaternionFromEuler((0, 0, obj_yaw)))
    return (ps.shape(obj), tuple(pos), tuple(quat))


def place(robot: Robot, ps: PlanningScene, obj: CatalogObject, g: GraspPlan, target_xy, table_z: float, rng,
          on_release=None, omap=None, arm=None) -> PlaceResult:
    """Put the held object down with its centre at target_xy on a table of height table_z.

    The wrist keeps the yaw relative to the base it had at the pick.  `on_release()` is
    called right before the fingers open.
    """
    t0 = robot.sim_time
    bx, by, byaw = robot.base_pose()
    psi = _wrap(g.psi - g.base_yaw + byaw)
    quat = topdown_quat(psi)
    zc = table_z + obj.size[2] / 2 + PLACE_DROP
    tcp_z = zc - g.tcp_to_center
    put = (target_xy[0], target_xy[1], tcp_z)
    # come in high enough that the held object's bottom clears everything set down nearby,
    # then straight down onto the free slot
    tallest = table_z
    for pr in ps.proxies.values():
        if math.hypot(pr.pos[0] - target_xy[0], pr.pos[1] - target_xy[1]) < 0.6:
            tallest = max(tallest, pr.pos[2] + pr.size[2] / 2)
    rise = max(0.10, tallest + LIFT_CLEAR - table_z)
    above = (target_xy[0], target_xy[1], tcp_z + min(rise, 0.35))
    held = held_proxy(ps, obj, g)
    free = arm_collision_fn(robot, ps, held=held)
    if omap is not None:
        free = _with_map(robot, free, omap, arm, obj=obj, held=held)
    with robot.saved_state():
        q_above = _ik_reachable(robot, above, quat, free, rng)
    if q_above is None:
        return PlaceResult(False, "no collision-free IK above the place slot", robot.sim_time - t0)
    path = plan_arm(robot, q_above, free, rng)
    if path is None:
        return PlaceResult(False, "no arm path to the place slot", robot.sim_time - t0)
    if not robot.move_arm(path, speed=0.6):
        return PlaceResult(False, "arm did not reach above the place slot", robot.sim_time - t0)
    with robot.saved_state():
        robot.set_arm_conf(q_above)
        down = cartesian_path(robot, above, put, quat, rng=rng)
    if down is None:
        return PlaceResult(False, "no straight descent to the place slot", robot.sim_time - t0)
    robot.move_arm(down, speed=0.3)
    if on_release is not None:
        on_release()
    # let go, and feel that the fingers are really apart before lifting the hand (a wide box
    # can hold them; lifting then would carry it off): a bounded number of tries
    for _ in range(RELEASE_TRIES):
        if robot.open_gripper() >= 2 * GRIPPER_MAX - 0.006:
            break
    robot.step(0.15)
    with robot.saved_state():
        up = cartesian_path(robot, robot.tcp_pose()[0], above, quat, rng=rng)
    robot.move_arm(up or [q_above], speed=0.4)
    return PlaceResult(True, "", robot.sim_time - t0)


def retreat(robot: Robot, ps: PlanningScene, rng, posture=TUCK, omap=None, arm=None) -> bool:
    """Back to a driving posture along a collision-free path (straight if planning fails)."""
    free = arm_collision_fn(robot, ps)
    if omap is not None:
        free = _with_map(robot, free, omap, arm)
    path = plan_arm(robot, posture, free, rng)
    return robot.move_arm(path or [posture], speed=0.8)
