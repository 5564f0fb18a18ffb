"""Execute the task planner's Steps in the PyBullet household and score what happened.

    from breakfast_cli.sim.executor import run_setup, Executor, SetupResult, ObjectOutcome

    result = run_setup(items, seed=0)                 # plan + world + robot + execute + score
    result = run_setup(items, seed=0, catalog=cat, scene=scene, detect=default_detector(cat),
                       captures=Path("caps"))         # annotated looks and the final table
    result.correct, result.objects, result.sim_seconds, result.wall_seconds
    result.to_json()  # {"correct", "objects": [{item, delivered, pe, me, ge, user_fetch,
                      #   pose_error_m}], "sim_seconds", "wall_seconds"} (issue 5's contract)

    # lower level, on a world you built (breakfast_cli.sim.world):
    ex = Executor(world, detect, seed=0)              # adds the robot at scene.robot_start
    result = ex.execute(steps)                        # steps = planner.plan(items, catalog, scene)

`detect(rgb, depth, intrinsics, pose) -> [Detection(label, position=(x, y, z) world, box=(x, y,
w, h), ...)]` sees only the rendered RGB-D frame and the camera pose from the robot's own
kinematics (perception's `load_detector().detect` by default; load it once with
`default_detector(catalog)` and pass it to every run_setup of a multi-day protocol).

The Executor works its world at TIME_STEP (1/120 s; grasps hold as at 240 Hz) and restores the
world's own step at the end; it keeps every object awake (a sleeping body is static to
the robot's fingers).  Bounds: MAX_LOOKS
head poses per look, OBJECT_SIM_BUDGET / OBJECT_WALL_BUDGET per object, NAV_TIMEOUT per drive,
bounded RRT iterations and time per arm motion; an unexpected error in a step fails that
object only.  Typical figures (bench/bench_setup.py, 2 cores): a 4-object setup takes ~8-9 s
wall and ~157 s simulated.

Steps: navigate (A* on the floor map, driven by the base motors; a navigate to the dining
table is folded into the place that follows it), look (head at the table's centre; when the
wanted object is not seen, pan left and right, then tilt the head up and down, up to
MAX_LOOKS views; everything seen becomes a collision proxy), pick (drive sideways and dock so
the object is in reach, look again from close by, top-down grasp from that PERCEIVED pose,
lift over the neighbours, verify by touch), place (dock at the dining slot, come in above
what is set down there, lower onto the table, relax and open, retreat, undock), ask_user (the
user carries a non-graspable object to its slot).  Every loop is bounded in steps and
simulated time; a failure ends that object's attempt and the run goes on with the next.

Scoring, against ground truth and only after the fact (never fed back to the robot):
  PE  perceived position off the true one by more than PE_TOL_XY horizontally or PE_TOL_Z
      vertically at the look that the pick used (2 cm: the slack between an open gripper
      and a 7 cm object is 2 cm a side), or the object never detected;
  GE  the fingers closed with the object between them, but it was not in the hand when the
      robot came to release it (slipped on lifting or dropped on the way);
  ME  it did not end upright (tilt < UPRIGHT_TOL; a sphere has no up) within SLOT_TOL (5 cm)
      of its slot on the dining table, for any reason (not found, IK, planning, a bad pose,
      a drop, a push).
A breakfast is correct when every graspable object is delivered (no ME).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from breakfast_cli.catalog import Catalog
from breakfast_cli.planning.planner import Step, plan
from breakfast_cli.scene import Scene

PE_TOL_XY = 0.02
PE_TOL_Z = 0.02
SLOT_TOL = 0.05
UPRIGHT_TOL = math.radians(15)
MAX_LOOKS = 6
REFINE_RADIUS = 0.10  # a second, closer look's detection is the same object within this
OBJECT_SIM_BUDGET = 150.0  # simulated seconds per object attempt
OBJECT_WALL_BUDGET = 60.0  # wall seconds per object attempt
TIME_STEP = 1.0 / 120.0  # physics step while the robot works (grasps hold as at 240 Hz)
LOOK_PANS = (0.0, -0.38, 0.38)  # head pan about the table centre first ...
LOOK_TILTS = (0.2, -0.2)  # ... then up and down (the paper's robot nodded until it saw it)


@dataclass
class ObjectOutcome:
    item: str
    delivered: bool
    pe: bool = False
    me: bool = False
    ge: bool = False
    user_fetch: bool = False
    pose_error_m: float | None = None
    reason: str = ""  # what the robot itself noticed (empty when all went well)

    def to_json(self) -> dict:
        d = asdict(self)
        d["note"] = d.pop("reason")  # the robot's own account of a failure: users want the why
        if d["pose_error_m"] is not None:
            d["pose_error_m"] = round(float(d["pose_error_m"]), 4)
        return d


@dataclass
class SetupResult:
    correct: bool
    objects: list[ObjectOutcome]
    sim_seconds: float
    wall_seconds: float
    log: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return {"correct": self.correct, "objects": [o.to_json() for o in self.objects],
                "sim_seconds": round(self.sim_seconds, 2), "wall_seconds": round(self.wall_seconds, 2)}


@dataclass
class _Attempt:
    """What happened to one object: the robot's beliefs and, apart, the truth for scoring."""

    item: str
    graspable: bool = True
    slot: int | None = None
    perceived: tuple | None = None
    perceived_yaw: float | None = None  # direction of a box's long horizontal axis
    truth_at_look: tuple | None = None  # scoring only
    closed_on_it: bool = False  # scoring only: object between the fingers at closing
    in_hand_at_release: bool = False  # scoring only
    grasp = None
    failed: str = ""
    user_fetch: bool = False


class _Budget(Exception):
    pass


class Executor:
    def __init__(self, world, detect, seed: int = 0, robot=None, captures: Path | None = None):
        import pybullet as p

        from breakfast_cli.sim.grasping import PlanningScene
        from breakfast_cli.sim.navigation import Navigator
        from breakfast_cli.sim.robot import Robot

        self.p = p
        self.world = world
        self.scene: Scene = world.scene
        self.catalog: Catalog = world.catalog
        self.detect = detect
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.captures = Path(captures) if captures else None
        self.robot = robot or Robot(world.client, start=self.scene.robot_start)
        self.nav = Navigator(self.scene)
        static = list(world.table_bodies.values()) + list(world.walls)
        self.ps = PlanningScene(world.client, static)
        self.placed: dict[str, tuple] = {}  # what the robot put on the dining table (belief)
        self.log: list[str] = []
        self.renders = 0
        self._dt0 = p.getPhysicsEngineParameters(physicsClientId=world.client)["fixedTimeStep"]
        self.robot.set_time_step(TIME_STEP)
        for b in world.bodies.values():
            # no sleeping bodies: a sleeping object acts as a static one against the robot's
            # multibody (fingers froze on a set-down mug, an arm would not knock a sleeper
            # over); honest contact costs ~30% more wall time
            p.changeDynamics(b, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING,
                             physicsClientId=world.client)

    # -- bookkeeping ---------------------------------------------------------------------
    def _say(self, msg: str) -> None:
        self.log.append(f"[{self.robot.sim_time:7.2f}s] {msg}")

    def _check_budget(self, a: _Attempt) -> None:
        if self.robot.sim_time - a._t0 > OBJECT_SIM_BUDGET or time.monotonic() - a._w0 > OBJECT_WALL_BUDGET:
            raise _Budget(f"time budget for the {a.item} spent")

    def _truth(self, item):  # scoring only
        return self.world.object_pose(item)

    # -- running ---------------------------------------------------------------------------
    def execute(self, steps: list[Step]) -> SetupResult:
        w0 = time.monotonic()
        s0 = self.robot.sim_time
        attempts: dict[str, _Attempt] = {}
        order: list[str] = []
        pending: list[Step] = []
        tasks: list[tuple[_Attempt, list[Step]]] = []
        for st in steps:  # group steps by object: the navigate before look/place belongs to it
            if st.object is None:
                pending.append(st)
                continue
            if st.object not in attempts:
                a = _Attempt(st.object, graspable=self.catalog.get(st.object).graspable)
                attempts[st.object] = a
                order.append(st.object)
                tasks.append((a, []))
            task = next(t for t in tasks if t[0].item == st.object)
            task[1].extend(pending + [st])
            pending = []
        for a, task_steps in tasks:
            a._t0, a._w0 = self.robot.sim_time, time.monotonic()
            for k, st in enumerate(task_steps):
                nxt = task_steps[k + 1] if k + 1 < len(task_steps) else None
                if st.slot is not None:
                    a.slot = st.slot
                if a.failed:
                    break
                try:
                    self._check_budget(a)
                    ok, why = self._run_step(st, a, nxt)
                except _Budget as e:
                    ok, why = False, str(e)
                except Exception as e:  # noqa: BLE001 - one object's fault must not end the run
                    ok, why = False, f"internal error in {st.action}: {type(e).__name__}: {e}"
                if not ok:
                    a.failed = why
                    self._say(f"{a.item}: {st.action} failed: {why}")
                    try:
                        self._recover()
                    except Exception as e:  # noqa: BLE001
                        self._say(f"recovery after the {a.item} failed too: {type(e).__name__}: {e}")
        self.robot.step(0.5)  # let everything come to rest before scoring
        self.robot.set_time_step(self._dt0)
        if self.captures:
            self._capture_final()
        outcomes = [self._score(attempts[i]) for i in order]
        return SetupResult(all(o.delivered for o in outcomes if not o.user_fetch), outcomes,
                           self.robot.sim_time - s0, time.monotonic() - w0, list(self.log))

    def _recover(self) -> None:
        """After a failure: open the hand, arm to the driving posture, back off the table."""
        from breakfast_cli.sim.grasping import retreat

        if self.robot.gripper_width() < 0.1:
            self.robot.open_gripper()
        retreat(self.robot, self.ps, self.rng)
        self._undock()

    def _undock(self) -> None:
        stage = getattr(self, "_stage", None)
        if stage is not None:
            self.nav.dock(self.robot, stage[:2])
            self._stage = None

    def _run_step(self, st: Step, a: _Attempt, nxt: Step | None = None) -> tuple[bool, str]:
        if st.action == "navigate":
            self._undock()
            if nxt is not None and nxt.action == "place" and nxt.table == st.table:
                return True, ""  # the place drives straight to the slot's work pose
            table = self.scene.tables[st.table]
            res = self.nav.go_to(self.robot, table.approach)
            self._say(f"drive to {st.table}: {'ok' if res.ok else res.reason} ({res.distance:.1f} m)")
            return res.ok, res.reason
        if st.action == "look":
            return self._look(st, a)
        if st.action == "pick":
            return self._pick(st, a)
        if st.action == "place":
            return self._place(st, a)
        if st.action == "ask_user":
            return self._ask_user(st, a)
        return False, f"unknown step action '{st.action}'"

    # -- look ------------------------------------------------------------------------------
    def _frame(self):
        from breakfast_cli.sim.camera import CameraPose, render_rgbd

        pose = CameraPose.from_eye_forward_up(*self.robot.camera_pose())
        self.renders += 1
        return render_rgbd(self.world.client, pose, seed=self.seed * 100003 + self.renders)

    def _look(self, st: Step, a: _Attempt) -> tuple[bool, str]:
        table = self.scene.tables[st.table]
        top = table.size[2]
        centre = (table.center[0], table.center[1], top)
        pan0, tilt0 = self.robot.head_angles_for(centre)
        views = [(pan0 + dp, tilt0) for dp in LOOK_PANS] + [(pan0, tilt0 + dt) for dt in LOOK_TILTS]
        views += [(pan0 + dp, tilt0 + dt) for dt in LOOK_TILTS for dp in LOOK_PANS[1:]]
        for k, (pan, tilt) in enumerate(views[:MAX_LOOKS]):
            self._check_budget(a)
            self.robot.point_head(pan, tilt)
            frame = self._frame()
            dets = self.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
            if self.captures:
                self._capture_look(frame, dets, a.item, k)
            # everything seen on this table becomes a collision proxy for arm planning
            for d in dets:
                if d.position is not None and d.label in self.catalog and d.label != a.item:
                    self.ps.add(d.label, self.catalog.get(d.label), d.position)
            mine = [d for d in dets if d.label == a.item and d.position is not None]
            if mine:
                d = max(mine, key=lambda d: d.score)
                a.perceived = tuple(float(v) for v in d.position)
                a.perceived_yaw = self._estimate_yaw(frame, d, top, a.item)
                a.truth_at_look = self._truth(a.item)  # scoring only
                self._say(f"look: {a.item} seen at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}, "
                          f"{a.perceived[2]:.3f}) in view {k + 1}")
                return True, ""
            self._say(f"look: no {a.item} in view {k + 1} (head {pan:+.2f}, {tilt:+.2f})")
        return False, f"the {a.item} was not detected in {min(len(views), MAX_LOOKS)} views"

    def _estimate_yaw(self, frame, det, table_z: float, item: str):
        """Yaw of a box's long axis from the depth pixels inside its detection box."""
        from breakfast_cli.sim.grasping import estimate_yaw

        obj = self.catalog.get(item)
        if obj.shape != "box" or abs(obj.size[0] - obj.size[1]) < 0.01:
            return None
        x, y, w, h = det.box
        ys, xs = np.mgrid[y:y + h, x:x + w]
        ys, xs = ys.ravel(), xs.ravel()
        z = frame.depth[ys, xs]
        ok = z > 0
        ys, xs, z = ys[ok], xs[ok], z[ok].astype(np.float64)
        intr = frame.intrinsics
        pc = np.stack([(xs - intr.cx) / intr.fx * z, (ys - intr.cy) / intr.fy * z, z], axis=1)
        pts = frame.pose.to_world(pc)
        near = np.hypot(pts[:, 0] - det.position[0], pts[:, 1] - det.position[1]) < max(obj.size[:2]) * 0.75
        pts = pts[near & (pts[:, 2] > table_z + 0.01)]
        return estimate_yaw(pts)  # the long horizontal axis

    # -- pick ------------------------------------------------------------------------------
    def _dock_at(self, table, target_xy) -> tuple[bool, str]:
        work, stage = self.nav.work_pose(table, target_xy)
        res = self.nav.go_to(self.robot, stage)
        if not res.ok:
            return False, res.reason
        self._stage = stage
        res = self.nav.dock(self.robot, work[:2])
        return res.ok, res.reason

    def _pick(self, st: Step, a: _Attempt) -> tuple[bool, str]:
        from breakfast_cli.sim.grasping import pick

        if a.perceived is None:
            return False, "nothing perceived to pick"
        table = self.scene.tables[st.table]
        ok, why = self._dock_at(table, a.perceived[:2])
        if not ok:
            return False, why
        self._look_closer(a, table)
        obj = self.catalog.get(a.item)
        res = pick(self.robot, self.ps, obj, a.perceived, a.perceived_yaw, table.size[2], self.rng, label=a.item,
                   on_closed=lambda: self._note_closed(a))
        self._say(f"pick {a.item}: {'ok' if res.ok else res.reason}"
                  + (f" (fingers {res.width * 100:.1f} cm apart)" if res.ok else ""))
        if not res.ok:
            return False, res.reason
        a.grasp = res.grasp
        self._undock()
        return True, ""

    def _look_closer(self, a: _Attempt, table) -> None:
        """Docked, look again at the object from close by; keep the nearer view's estimate."""
        self.robot.look_at(a.perceived)
        frame = self._frame()
        dets = self.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
        if self.captures:
            self._capture_look(frame, dets, a.item, 99)
        mine = [d for d in dets if d.label == a.item and d.position is not None
                and math.dist(d.position[:2], a.perceived[:2]) < REFINE_RADIUS]
        for d in dets:
            if d.position is not None and d.label in self.catalog and d.label != a.item:
                self.ps.add(d.label, self.catalog.get(d.label), d.position)
        if not mine:
            self._say(f"look closer: {a.item} not seen again; keeping the first estimate")
            return
        d = min(mine, key=lambda d: math.dist(d.position[:2], a.perceived[:2]))
        a.perceived = tuple(float(v) for v in d.position)
        a.perceived_yaw = self._estimate_yaw(frame, d, table.size[2], a.item)
        a.truth_at_look = self._truth(a.item)  # scoring only
        self._say(f"look closer: {a.item} at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}, {a.perceived[2]:.3f})")

    def _note_closed(self, a: _Attempt) -> None:
        """Scoring only: is the object between the fingers as they close?"""
        (ox, oy, oz), _ = self._truth(a.item)
        tp, tq = self.robot.tcp_pose()
        a.closed_on_it = math.hypot(ox - tp[0], oy - tp[1]) < 0.05 and abs(oz - tp[2]) < 0.15

    # -- place -----------------------------------------------------------------------------
    def _place(self, st: Step, a: _Attempt) -> tuple[bool, str]:
        from breakfast_cli.sim.grasping import place, retreat

        if a.grasp is None:
            return False, "nothing in the hand to place"
        if not self.robot.holding():
            a.in_hand_at_release = self._in_hand_truth(a)
            return False, f"the {a.item} is no longer in the hand"
        table = self.scene.tables[st.table]
        slot_xy = table.to_world(table.slots[st.slot])
        ok, why = self._dock_at(table, slot_xy)
        if not ok:
            return False, why
        for label, (xyz, obj) in self.placed.items():
            self.ps.add(label, obj, xyz)
        obj = self.catalog.get(a.item)
        res = place(self.robot, self.ps, obj, a.grasp, slot_xy, table.size[2], self.rng,
                    on_release=lambda: self._note_release(a))
        self._say(f"place {a.item} at slot {st.slot}: {'ok' if res.ok else res.reason}")
        if not res.ok:
            return False, res.reason
        self.placed[a.item] = ((slot_xy[0], slot_xy[1], table.size[2] + obj.size[2] / 2), obj)
        self.ps.add(a.item, obj, self.placed[a.item][0])  # the arm must not sweep it over on the way out
        retreat(self.robot, self.ps, self.rng)
        self._undock()
        return True, ""

    def _note_release(self, a: _Attempt) -> None:
        a.in_hand_at_release = self._in_hand_truth(a)

    def _in_hand_truth(self, a: _Attempt) -> bool:  # scoring only
        (ox, oy, oz), _ = self._truth(a.item)
        tp, _ = self.robot.tcp_pose()
        return math.dist((ox, oy, oz), tp) < 0.2 and self.robot.holding()

    # -- the user's part ---------------------------------------------------------------------
    def _ask_user(self, st: Step, a: _Attempt) -> tuple[bool, str]:
        """The user carries a non-graspable object to its slot (their hands, not the robot's)."""
        a.user_fetch = True
        dining = self.scene.dining
        if st.slot is not None and st.slot < len(dining.slots):
            pos, yaw = self.world.rest_pose(a.item, dining.name, dining.slots[st.slot])
            self.world.set_object_pose(a.item, (pos[0], pos[1], pos[2] + 0.002), yaw)
        self._say(f"asked the user to bring the {a.item}")
        return True, ""

    # -- scoring (ground truth, after the fact) --------------------------------------------------
    def _score(self, a: _Attempt) -> ObjectOutcome:
        if a.user_fetch or not a.graspable:
            return ObjectOutcome(a.item, True, user_fetch=True, reason=a.failed)
        pe = True
        if a.perceived is not None and a.truth_at_look is not None:
            t = a.truth_at_look[0]
            pe = (math.hypot(a.perceived[0] - t[0], a.perceived[1] - t[1]) > PE_TOL_XY
                  or abs(a.perceived[2] - t[2]) > PE_TOL_Z)
        ge = a.closed_on_it and not a.in_hand_at_release
        dining = self.scene.dining
        err = None
        upright = False
        at_slot = False
        if a.slot is not None:
            sx, sy = dining.to_world(dining.slots[a.slot])
            (x, y, z), q = self._truth(a.item)
            err = math.hypot(x - sx, y - sy)
            m = np.array(self.p.getMatrixFromQuaternion(q)).reshape(3, 3)
            obj = self.catalog.get(a.item)
            # a sphere has no up; anything else must stand as it stood
            upright = obj.shape == "sphere" or math.acos(max(-1.0, min(1.0, m[2, 2]))) < UPRIGHT_TOL
            on = self.world.on_table(a.item) == dining.name
            at_slot = on and err < SLOT_TOL
        delivered = at_slot and upright
        return ObjectOutcome(a.item, delivered, pe=pe, me=not delivered, ge=ge, pose_error_m=err, reason=a.failed)

    # -- pictures ----------------------------------------------------------------------------
    def _capture_look(self, frame, dets, item, k) -> None:
        import cv2

        from breakfast_cli.perception.observe import annotate

        self.captures.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(self.captures / f"look-{len(self.log):03d}-{item}-{k + 1}.png"), annotate(frame.rgb, dets))

    def _capture_final(self) -> None:
        """The dining table from the far side, above it: the robot, back at its approach pose,
        would otherwise stand between a head-height view and the table."""
        import cv2

        from breakfast_cli.sim.camera import CameraPose, render_rgbd

        dining = self.scene.dining
        ax, ay, _ = dining.approach
        cx, cy, top = dining.center[0], dining.center[1], dining.size[2]
        away = np.array([cx - ax, cy - ay])
        away /= np.linalg.norm(away) or 1.0
        eye = np.array([cx + 0.9 * away[0], cy + 0.9 * away[1], top + 0.85])
        target = np.array([cx, cy, top])
        pose = CameraPose.from_eye_forward_up(eye, target - eye, (0.0, 0.0, 1.0))
        frame = render_rgbd(self.world.client, pose, seed=self.seed, noise=False)
        self.captures.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(self.captures / "dining-final.png"), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))


def default_detector(catalog: Catalog | None = None):
    """The perception module's shipped detector's detect method."""
    from breakfast_cli.perception.detector import load_detector

    return load_detector(None, catalog).detect


def run_setup(items, seed: int = 0, catalog: Catalog | None = None, scene: Scene | None = None, detect=None,
              captures: Path | None = None) -> SetupResult:
    """Plan, build the household (seeded), run the robot, score.  One DIRECT client per call."""
    from breakfast_cli.catalog import load_catalog
    from breakfast_cli.scene import load_scene
    from breakfast_cli.sim.world import open_world

    w0 = time.monotonic()
    catalog = catalog or load_catalog()
    scene = scene or load_scene(catalog=catalog)
    items = list(catalog.canonical(items))
    steps = plan(items, catalog, scene)
    detect = detect or default_detector(catalog)
    with open_world(scene, catalog, seed=seed) as world:
        ex = Executor(world, detect, seed=seed, captures=captures)
        result = ex.execute(steps)
    result.wall_seconds = time.monotonic() - w0
    return result
