"""Execute the task planner's Steps with the robot's own senses, and report what it believes.

    ex = Executor(port, scene, catalog, detect, localiser, seed=0, recovery=True,
                  camera_correction=None)   # a stored head-camera calibration (robot.calibration)
    report = ex.execute(steps)       # steps = planner.plan(items, catalog, scene)
    ex.close()

    # or one task-level action at a time (breakfast_cli.env does), for ObjectReports `a`:
    ok, why, noticed = ex.try_step(step, a, next_step)   # budget checked; noticed: a Retry or None
    ex.fail(a, action, why)          # after a failure: note it, open the hand, back off
    ex.navigate / look / pick / place / ask_user (step, a)   # what run_step dispatches to
    ex.last_view                     # the latest look's last frame, detections and its choice
    ex.omap                          # its obstacle map of the tables (robot/occupancy.py)
    ex.costs, ex.lookalike_catches   # CPU s its map took, base views driven; close looks that
                                     # saw a look-alike instead of the object
    report = ex.finish(objects, s0, w0)

The executor is handed the robot's port (a Fetch's sensors and motors as plain data:
breakfast_cli.port.FetchPort, served by the world's Hardware over a channel), the map (the
scene file), the catalog, a detector and a localiser.  Nothing reachable from it is a world
object: it asks the person for what it cannot grasp through the port, and it says what step
it starts by publishing "narration" on the port (a video's caption, a GUI's step line), one
way: nothing comes back.  Its `RobotReport` says only what
the robot believed: what it perceived in which frame, where it thought it was, which moments
it stamped (grasp closing, release) and why it gave up; the world scores that report against
its own log of the truth afterwards (breakfast_cli.world.scoring).

`detect(rgb, depth, intrinsics, pose) -> [Detection]` sees the rendered RGB-D frame and the
camera pose the robot BELIEVES (its estimated base, its head encoders, its nominal camera
mount), as a real robot's perception does.

The Executor works at TIME_STEP (1/120 s; grasps hold as at 240 Hz) and restores the world's
own step at the end.  Bounds: MAX_LOOKS head poses and MAX_BASE_VIEWS base poses per look,
three base poses per pick, OBJECT_SIM_BUDGET /
OBJECT_CPU_BUDGET per object (retries included), NAV_TIMEOUT per drive, bounded RRT
iterations per arm motion; an unexpected error in a step fails that object only.

Steps: navigate (A* on the floor map, driven by the base motors on the pose estimate; a
navigate to the dining table is folded into the place that follows it), look (head at the
table's centre; when the wanted object is not seen, pan left and right, then tilt the head up
and down, up to MAX_LOOKS views, in the camera's 320x240 mode; still not found, or a
look-alike competing at the same place, up to MAX_BASE_VIEWS next-best base poses along the
table (robot/views.py); detections fused across the views; everything seen becomes a
collision proxy and every depth frame goes into the obstacle map), pick (drive sideways and
dock so the object is in reach, look again from close by at 640x480 and check it is not its
look-alike, a top-down grasp from that PERCEIVED pose chosen for clearance in the map
(robot/clearance.py); hidden from there or no free way in: dock PICK_SHIFT to one side and
try again, at most three base poses; lift over the neighbours, verify by the gripper's
feedback), place (dock at the dining slot, come in above what is set down there, lower onto
the table, relax and open, retreat, look at what it set down, undock), ask_user (the user carries a non-graspable object to its
slot).

Recovery (on unless recovery=False), as the paper's own Fetch code retried failed picks,
bounded by MAX_RETRIES and the object's budget, each retry after a fresh look:
  - a pick that the gripper says came up empty: look again and pick again;
  - a drop (the hand is empty when the robot comes to place): back to the table it came
    from, look, pick, carry again;
  - a set-down that its own camera sees as not upright or off its slot: pick it up from the
    dining table and set it down again.
"""

from __future__ import annotations

import copy
import math
import time
from dataclasses import dataclass, field

import numpy as np

from breakfast_cli.house.catalog import Catalog
from breakfast_cli.house.scene import Scene
from breakfast_cli.planning.planner import Step

SLOT_TOL = 0.05  # the robot's own check of a set-down uses the scorer's tolerance
UPRIGHT_Z_TOL = 0.025  # a set-down object whose centre sits this far from its upright height lies
MAX_LOOKS = 6
MAX_BASE_VIEWS = 2  # other base poses along the table a look may drive to (next-best views)
BASE_VIEW_PANS = (0.0, -0.3, 0.3)  # head poses at each of them
PICK_SHIFT = 0.22  # m along the table edge the base docks beside the object when it is hidden or the way in blocked
MAX_RETRIES = 2  # recovery attempts per object beyond the first
REFINE_RADIUS = 0.10  # a second, closer look's detection is the same object within this
CLOSE_MARGIN = 0.0  # a look-alike beats the wanted label at the close look when it scores this much higher
OBJECT_SIM_BUDGET = 150.0  # simulated seconds per object attempt
OBJECT_CPU_BUDGET = 60.0  # CPU seconds (mind and hardware) per object attempt (a guard against a hang)


def budget_clock(port) -> float:
    """The clock of the hang guard: CPU time of this thread and of the hardware serving it.  A
    wall clock would let a busy machine (or a worker sharing its process) spend an object's
    budget and change the outcome of a seed; one attempt costs a few CPU seconds however
    loaded the machine is."""
    return time.thread_time() + port.compute_seconds()
TIME_STEP = 1.0 / 120.0  # physics step while the robot works (grasps hold as at 240 Hz)
LOOK_PANS = (0.0, -0.38, 0.38)  # head pan about the table centre first ...
LOOK_TILTS = (0.2, -0.2)  # ... then up and down (the paper's robot nodded until it saw it)
# The views that scan a table for the object are taken in the camera's 320x240 mode (a
# quarter of the pixels to render and read: enough to find it and to dock in front of it);
# the close look before a grasp and the check of a set-down are taken at 640x480.
SCAN_MODE = "qvga"


@dataclass
class PickTry:
    """One grasp attempt as the robot saw it: which frame's detection it used, what it stamped."""

    frame: int | None = None
    perceived: tuple | None = None
    closed_tag: str | None = None
    release_tag: str | None = None
    dropped: bool = False  # the robot felt the hand empty before it could release


@dataclass
class ObjectReport:
    item: str
    graspable: bool = True
    slot: int | None = None
    source_table: str | None = None
    failed: str = ""
    user_fetch: bool = False
    attempts: int = 0
    tries: list[PickTry] = field(default_factory=list)
    recoveries: list[str] = field(default_factory=list)  # what the robot noticed and retried
    views: int = 0  # camera looks it took for this object (scans, close looks, checks)
    grasp_axis: str | None = None  # the grasp it closed: "lateral" | "forward" | "diagonal"
    grasp_approach: str | None = None  # how the hand came in ("top": straight down)

    # working beliefs (not reported)
    perceived: tuple | None = None
    perceived_yaw: float | None = None
    frame: int | None = None
    grasp: object = None


@dataclass
class LookView:
    """The last view a look took: its frame, everything detected in it, and the detection of
    the wanted object the look chose (None when it was not seen)."""

    table: str
    frame: object
    detections: list
    chosen: object = None


@dataclass
class RobotReport:
    objects: list[ObjectReport]
    checks: list[dict]  # {"tag", "kind": "look" | "place", "base": (x, y, yaw), "eye": (x, y, z) | None}
    log: list[str]
    sim_seconds: float
    wall_seconds: float


class OutOfBudget(Exception):
    pass


class Retry(Exception):
    """The robot noticed something it can recover from (empty pick, drop, bad set-down)."""

    def __init__(self, kind: str, why: str, table: str | None = None):
        super().__init__(why)
        self.kind = kind
        self.table = table


class Executor:
    def __init__(self, hardware, scene: Scene, catalog: Catalog, detect, localiser, seed: int = 0,
                 recovery: bool = True, captures=None, camera_correction: dict | None = None):
        from breakfast_cli.robot.grasping import PlanningScene
        from breakfast_cli.robot.navigation import Navigator
        from breakfast_cli.robot.robot import Robot

        self.hw = hardware
        self.scene = scene
        self.catalog = catalog
        self.detect = detect
        self.seed = seed
        self.recovery = recovery
        self.captures = captures
        self.rng = np.random.default_rng(seed)
        self.robot = Robot(hardware, scene, localiser, camera_correction)
        self.localiser = localiser
        self.nav = Navigator(scene)
        self.ps = PlanningScene(self.robot.client, self.robot.model.static)
        from breakfast_cli.robot.clearance import ArmVolume
        from breakfast_cli.robot.occupancy import ObstacleMap

        self.omap = ObstacleMap(scene)  # what its depth saw on the tables (robot/occupancy.py)
        self.arm = ArmVolume(self.robot)
        self._seen_close = True  # whether the latest close look saw the object again
        self._lookviews: dict[int, LookView] = {}  # the current look's views by number
        self.lookalike_catches = 0  # close looks that saw a look-alike instead of the object
        self.costs = {"map_cpu_s": 0.0, "base_views": 0, "base_view_sim_s": 0.0}  # what the map and views cost
        self.placed: dict[str, tuple] = {}  # what the robot put on the dining table (belief)
        self.measured_tables: dict[str, dict] = {}  # what it measured of each table (robot/table_survey.py)
        self.log: list[str] = []
        self.checks: list[dict] = []
        self._stage = None
        self.last_view: LookView | None = None  # the latest look's last view (breakfast_cli.env shows it)
        self._dt0 = hardware.dt
        self.robot.set_time_step(TIME_STEP)
        # where it was told it starts counts as a belief like any other (scored after the fact)
        self.hw.stamp("start")
        self._belief_check("start", "start")

    def close(self) -> None:
        self.robot.close()

    def budget_clock(self) -> float:
        return budget_clock(self.hw)

    # -- bookkeeping ---------------------------------------------------------------------
    def _say(self, msg: str) -> None:
        self.log.append(f"[{self.robot.sim_time:7.2f}s] {msg}")

    def _narrate(self, text: str) -> None:
        self.hw.publish("narration", {"text": text})  # out only: nothing comes back

    def _check_budget(self, a: ObjectReport) -> None:
        if self.robot.sim_time - a._t0 > OBJECT_SIM_BUDGET or budget_clock(self.hw) - a._w0 > OBJECT_CPU_BUDGET:
            raise OutOfBudget(f"time budget for the {a.item} spent")

    def _belief_check(self, tag: str, kind: str, eye=None) -> None:
        """Record where the robot believed it was at this moment (scored against the truth later)."""
        self.checks.append({"tag": tag, "kind": kind, "base": tuple(self.robot.base_pose()),
                            "eye": tuple(eye) if eye is not None else None})
        self.hw.publish("belief_check", dict(self.checks[-1]))  # one way: a recording's /base_pose

    # -- running ---------------------------------------------------------------------------
    def execute(self, steps: list[Step]) -> RobotReport:
        w0 = time.monotonic()
        s0 = self.robot.sim_time
        tasks = object_tasks(steps, self.catalog)
        for a, task_steps in tasks:
            self._run_object(a, task_steps)
        return self.finish([a for a, _ in tasks], s0, w0)

    def finish(self, objects: list[ObjectReport], s0: float, w0: float) -> RobotReport:
        """Let everything come to rest before scoring, restore the world's step, report."""
        self.robot.step(0.5)
        self.robot.set_time_step(self._dt0)
        return RobotReport(list(objects), list(self.checks), list(self.log), self.robot.sim_time - s0,
                           time.monotonic() - w0)

    def start_object(self, a: ObjectReport, sim_t0: float | None = None, cpu_t0: float | None = None) -> None:
        """Start the object's time budget (now, or at the given readings of sim_time and budget_clock)."""
        a._t0 = self.robot.sim_time if sim_t0 is None else sim_t0
        a._w0 = budget_clock(self.hw) if cpu_t0 is None else cpu_t0

    def _run_object(self, a: ObjectReport, task_steps: list[Step]) -> None:
        self.start_object(a)
        for st in task_steps:
            if st.slot is not None:
                a.slot = st.slot
            if st.action in ("look", "pick"):
                a.source_table = st.table
        a.attempts = 1 if a.graspable else 0
        k = 0
        while k < len(task_steps):
            st = task_steps[k]
            nxt = task_steps[k + 1] if k + 1 < len(task_steps) else None
            ok, why, noticed = self.try_step(st, a, nxt)
            if noticed is not None:
                restart = self._plan_retry(a, noticed, task_steps)
                if restart is not None:
                    k = restart
                    continue
            if not ok:
                self.fail(a, st.action, why)
                return
            k += 1

    def try_step(self, st: Step, a: ObjectReport, nxt: Step | None = None) -> tuple[bool, str, Retry | None]:
        """One step for object `a`, its budget checked first: (ok, why, what the robot noticed
        and could retry after, or None).  An unexpected error fails this step only."""
        try:
            self._check_budget(a)
            ok, why = self.run_step(st, a, nxt)
            return ok, why, None
        except Retry as r:
            self._say(f"{a.item}: {r}")
            return False, str(r), r
        except OutOfBudget as e:
            return False, str(e), None
        except Exception as e:  # noqa: BLE001 - one object's fault must not end the run
            return False, f"internal error in {st.action}: {type(e).__name__}: {e}", None

    def fail(self, a: ObjectReport, action: str, why: str) -> None:
        """The object's attempt failed: note why, open the hand, back off to the driving posture."""
        a.failed = why
        self._say(f"{a.item}: {action} failed: {why}")
        self._narrate(f"{a.item}: {action} failed")
        try:
            self._recover_posture()
        except Exception as e:  # noqa: BLE001
            self._say(f"recovery after the {a.item} failed too: {type(e).__name__}: {e}")

    def forget_attempt(self, a: ObjectReport, kind: str) -> None:
        """After noticing trouble (a Retry's kind): what was perceived and grasped is stale; a
        set-down seen bad no longer counts as placed."""
        a.perceived = None
        a.grasp = None
        if kind == "bad set-down":
            self.placed.pop(a.item, None)
            self.ps.remove(a.item)

    def _plan_retry(self, a: ObjectReport, r: Retry, task_steps: list[Step]) -> int | None:
        """Where to restart the object's steps after what the robot noticed, or None to give up."""
        self._narrate(f"{a.item}: {r.kind}, retrying" if self.recovery and a.attempts <= MAX_RETRIES
                      else f"{a.item}: {r.kind}")
        if not self.recovery or a.attempts > MAX_RETRIES:
            return None
        a.attempts += 1
        a.recoveries.append(r.kind)
        self._recover_posture()
        self.forget_attempt(a, r.kind)
        if r.kind == "bad set-down":
            # pick it up again from the dining table, where it was seen
            dining = self.scene.dining.name
            self._redo = [Step("look", object=a.item, table=dining), Step("pick", object=a.item, table=dining)]
        else:
            self._redo = None
        # restart from the look (for a drop: from the drive back to the source table)
        for i, st in enumerate(task_steps):
            if r.kind == "empty pick" and st.action == "look" and st.table == r.table:
                return i
            if r.kind == "drop" and st.action == "navigate" and st.table == a.source_table:
                return i
            if r.kind == "bad set-down" and st.action == "navigate" and st.table == self.scene.dining.name:
                task_steps[i:i] = self._redo  # look and pick at the dining table, then carry on
                return i
        return None

    def _recover_posture(self) -> None:
        """After a failure: open the hand, arm to the driving posture, back off the table."""
        from breakfast_cli.robot.grasping import retreat

        if self.robot.gripper_width() < 0.1:
            self.robot.open_gripper()
        retreat(self.robot, self.ps, self.rng, omap=self.omap, arm=self.arm)
        self._undock()

    def _undock(self) -> None:
        if self._stage is not None:
            self.nav.dock(self.robot, self._stage[:2])
            self._stage = None

    # -- the task-level actions, one method each (breakfast_cli.env drives them one at a time) ----
    def run_step(self, st: Step, a: ObjectReport, nxt: Step | None = None) -> tuple[bool, str]:
        """One planner Step for object `a` (`nxt`: the step after it); may raise Retry or OutOfBudget."""
        if st.action == "navigate":
            return self.navigate(st, nxt)
        if st.action == "look":
            self._narrate(f"look for {st.object} on {st.table}")
            return self.look(st, a)
        if st.action == "pick":
            self._narrate(f"pick {st.object}")
            return self.pick(st, a)
        if st.action == "place":
            self._narrate(f"place {st.object} at slot {st.slot} of {st.table}")
            return self.place(st, a)
        if st.action == "ask_user":
            self._narrate(f"ask the user for the {st.object}")
            return self.ask_user(st, a)
        return False, f"unknown step action '{st.action}'"

    def navigate(self, st: Step, nxt: Step | None = None) -> tuple[bool, str]:
        self._undock()
        if nxt is not None and nxt.action == "place" and nxt.table == st.table:
            return True, ""  # the place drives straight to the slot's work pose
        self._narrate(f"navigate to {st.table}")
        table = self.scene.tables[st.table]
        res = self.nav.go_to(self.robot, table.approach)
        self._say(f"drive to {st.table}: {'ok' if res.ok else res.reason} ({res.distance:.1f} m)")
        return res.ok, res.reason

    def _survey_frame(self):
        """A frame for measuring a table; its detections go out like every frame's (a recording's
        /head_camera/rgb/detections has one message a frame)."""
        frame = self._frame(SCAN_MODE)
        self._detect(frame)
        return frame

    def _measure_table(self, name: str) -> None:
        """Before the first grasp or place at a table: its top's height and near edge from the
        robot's own depth (robot/table_survey.py); the planning scene, the obstacle map and every
        later step use what it measured instead of the marks."""
        from breakfast_cli.robot.occupancy import ObstacleMap
        from breakfast_cli.robot.table_survey import end_point, look_point, measure_table, slid

        if name in self.measured_tables:
            return
        marked = self.scene.tables[name]
        self.robot.look_at(look_point(marked, self.robot.base_pose()[:2]))
        frame = self._survey_frame()
        base = self.robot.base_pose()[:2]
        table, facts = measure_table(frame, marked, base)
        if table is not None and marked.slots and facts.get("near_edge_seen") and not facts["ends_seen"]:
            # where it places, the slots run along the near edge: its ends say where along it they are
            slides = []
            for end in (-1.0, 1.0):
                self.robot.look_at(end_point(table, base, end))
                _, more = measure_table(self._survey_frame(), table, base)
                if more.get("ends_seen"):
                    slides.append(more["edge_slide_m"])
            if slides:
                table = slid(table, base, sum(slides) / len(slides))
                facts.update({"ends_seen": len(slides), "edge_slide_m": round(sum(slides) / len(slides), 4)})
        self.measured_tables[name] = facts
        self._say(f"measure {name}: " + ", ".join(f"{k} {v}" for k, v in facts.items()))
        if table is None:
            return
        self.scene.tables[name] = table
        self.robot.model.move_table(table)
        self.omap.grids[name] = ObstacleMap(self.scene, tables=[name]).grids[name]

    def look(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """Look for a.item on st.table (at the dining table: docked at its slot, to check it)."""
        if st.table == self.scene.dining.name and self._stage is None and a.slot is not None:
            ok, why = self._dock_at(self.scene.dining, self.scene.dining.to_world(self.scene.dining.slots[a.slot]))
            if not ok:
                return False, why
        self._measure_table(st.table)
        return self._look(st, a)

    # -- look ------------------------------------------------------------------------------
    def _frame(self, mode: str = "vga"):
        self.localiser.correct_now(self.robot.hw)
        return self.robot.frame(mode)

    def _detect(self, frame) -> list:
        dets = self.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
        self.hw.publish("detections", {"frame": frame.index, "detections": [  # one way, plain copies
            {"label": d.label, "score": float(d.score), "box": [int(v) for v in d.box],
             "position": None if d.position is None else [float(v) for v in d.position]} for d in dets]})
        return dets

    def _seen(self, frame, dets, a: ObjectReport, exclude_self=True) -> None:
        """Everything seen on this table becomes a collision proxy for arm planning."""
        for d in dets:
            if d.position is not None and d.label in self.catalog and (d.label != a.item or not exclude_self):
                self.ps.add(d.label, self.catalog.get(d.label), d.position)

    def use_detection(self, a: ObjectReport, frame, d, table_z: float) -> None:
        a.perceived = tuple(float(v) for v in d.position)
        a.perceived_yaw = self._estimate_yaw(frame, d, table_z, a.item)
        a.frame = frame.index
        self.hw.publish("object_estimate", {"item": a.item, "position": a.perceived, "yaw": a.perceived_yaw,
                                            "frame": frame.index})
        self._belief_check(f"frame:{frame.index}", "look", frame.pose.t)

    def _map_frame(self, frame, dets, a: ObjectReport) -> None:
        """Everything the frame's depth saw on the tables into the obstacle map, except the
        object being fetched (the one its fingers must reach)."""
        t0 = time.thread_time()
        obj = self.catalog.get(a.item)
        r = _bound_radius(obj)
        explained = [(d.position, r, obj.size[2]) for d in dets if d.label == a.item and d.position is not None]
        self.omap.integrate(frame, explained)
        self.costs["map_cpu_s"] += time.thread_time() - t0
        # one way, a plain copy: a recording's /obstacle_map (what the arm plans around)
        self.hw.publish("obstacle_map", {"points": self.omap.occupied_points().astype(np.float32)})

    def _take_view(self, st: Step, a: ObjectReport, k: int, mode: str = SCAN_MODE):
        """One frame and its detections: seen objects become proxies, the depth goes into the map."""
        frame = self._frame(mode)
        dets = self._detect(frame)
        a.views += 1
        self.last_view = LookView(st.table, frame, list(dets))
        self._lookviews[k] = self.last_view
        if self.captures:
            self._capture_look(frame, dets, a.item, k)
        self._seen(frame, dets, a)
        self._map_frame(frame, dets, a)
        return frame, dets

    def _look(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """Scan the table with the head; when the object is not found, or a look-alike competes
        with it at the same place, look again from other base poses (next-best views), fusing
        what every view detected.  Bounded: MAX_LOOKS head poses here, MAX_BASE_VIEWS places
        of BASE_VIEW_PANS head poses each, and the object's time budget."""
        from breakfast_cli.robot.views import DECIDE_MARGIN, FusedDetections, lookalikes

        table = self.scene.tables[st.table]
        top = table.size[2]
        centre = (table.center[0], table.center[1], top)
        if st.table == self.scene.dining.name and a.slot is not None:
            centre = (*table.to_world(table.slots[a.slot]), top)
        pan0, tilt0 = self.robot.head_angles_for(centre)
        views = [(pan0 + dp, tilt0) for dp in LOOK_PANS] + [(pan0, tilt0 + dt) for dt in LOOK_TILTS]
        views += [(pan0 + dp, tilt0 + dt) for dt in LOOK_TILTS for dp in LOOK_PANS[1:]]
        fused = FusedDetections()
        frames = {}
        self._lookviews = {}
        rivals = lookalikes(self.catalog, a.item)
        rejected = getattr(a, "_rejected", [])
        n = 0

        def decided():
            track, margin = fused.decide(a.item, rivals, exclude=rejected)
            return track, margin, track is not None and (not rivals or margin >= DECIDE_MARGIN)

        for pan, tilt in views[:MAX_LOOKS]:
            self._check_budget(a)
            self.robot.point_head(pan, tilt)
            frame, dets = self._take_view(st, a, n)
            frames[n] = frame
            fused.add(dets, n)
            n += 1
            if decided()[2]:
                return self._chose(st, a, fused, frames, top, n, rivals)
            self._say(f"look: no {a.item} in view {n} (head {pan:+.2f}, {tilt:+.2f})"
                      if not fused.candidates(a.item) else
                      f"look: the {a.item} and a look-alike compete (view {n})")
        places = 1
        if self._stage is None and table.role == "kitchen":
            places += self._look_from_elsewhere(st, a, table, fused, frames, decided, n)
            n = len(frames)
            if decided()[2]:
                return self._chose(st, a, fused, frames, top, n, rivals)
        track, margin, _ = decided()
        if track is not None and margin > 0:
            self._say(f"look: the {a.item} is the likelier of its look-alikes (margin {margin:.2f}); taking it")
            return self._chose(st, a, fused, frames, top, n, rivals)
        if track is not None:
            return False, (f"the {a.item} could not be told from its look-alike in {n} views from {places} "
                           f"place{'s' if places > 1 else ''}")
        return False, f"the {a.item} was not detected in {n} views" + (f" from {places} places" if places > 1 else "")

    def _look_from_elsewhere(self, st, a, table, fused, frames, decided, n) -> int:
        """Drive to the next-best base poses along the table and look from each; returns how
        many places it looked from."""
        from breakfast_cli.robot.views import base_view_candidates, next_best_view

        visited = [self.robot.base_pose()]
        cands = base_view_candidates(table, self.nav)
        places = 0
        top = table.size[2]
        for _ in range(MAX_BASE_VIEWS):
            self._check_budget(a)
            pose = next_best_view(self.omap, table, cands, visited)
            if pose is None:
                break
            visited.append(pose)
            s0 = self.robot.sim_time
            res = self.nav.go_to(self.robot, pose)
            self.costs["base_views"] += 1
            if not res.ok:
                self._say(f"look: could not drive to another view of {st.table}: {res.reason}")
                continue
            places += 1
            ahead = (pose[0] + math.cos(pose[2]) * 0.95, pose[1] + math.sin(pose[2]) * 0.95, top)
            pan0, tilt0 = self.robot.head_angles_for(ahead)
            self._say(f"look: from elsewhere along {st.table} ({pose[0]:.2f}, {pose[1]:.2f})")
            for dp in BASE_VIEW_PANS:
                self._check_budget(a)
                self.robot.point_head(pan0 + dp, tilt0)
                frame, dets = self._take_view(st, a, len(frames))
                frames[len(frames)] = frame
                fused.add(dets, len(frames) - 1)
                if decided()[2]:
                    break
            self.costs["base_view_sim_s"] += self.robot.sim_time - s0
            if decided()[2]:
                break
        return places

    def _chose(self, st, a, fused, frames, top, n, rivals) -> tuple[bool, str]:
        track, margin = fused.decide(a.item, rivals, exclude=getattr(a, "_rejected", []))
        view, seen = track.last_by_label[a.item]
        d = copy.copy(seen)
        d.position = tuple(float(v) for v in track.position)  # the fused position
        # the view it came from is the look's last view, with the fused detection in it (an
        # agent driving breakfast_cli.env picks from there)
        lv = self._lookviews.get(view, self.last_view)
        lv.detections = [d if x is seen else x for x in lv.detections]
        lv.chosen = d
        self.last_view = lv
        self.use_detection(a, frames[view], d, top)
        self._say(f"look: {a.item} seen at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}, "
                  f"{a.perceived[2]:.3f}) in view {n}" + (f" (margin {margin:.2f} over its look-alike)"
                                                          if rivals and len(track.votes) > 1 else ""))
        return True, ""

    def _estimate_yaw(self, frame, det, table_z: float, item: str):
        """Yaw of a box's long axis (a square box's faces, modulo 90 degrees) from the depth
        pixels inside its detection box."""
        from breakfast_cli.robot.grasping import estimate_square_yaw, estimate_yaw

        obj = self.catalog.get(item)
        if obj.shape != "box":
            return None
        square = abs(obj.size[0] - obj.size[1]) <= 0.01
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
        return estimate_square_yaw(pts) if square else estimate_yaw(pts)  # faces mod 90 deg / long axis

    # -- pick ------------------------------------------------------------------------------
    def _dock_at(self, table, target_xy) -> tuple[bool, str]:
        work, stage = self.nav.work_pose(table, target_xy)
        res = self.nav.go_to(self.robot, stage)
        if not res.ok:
            return False, res.reason
        self._stage = stage
        res = self.nav.dock(self.robot, work[:2])
        return res.ok, res.reason

    def pick(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        from breakfast_cli.robot.clearance import grasp_axis
        from breakfast_cli.robot.grasping import pick

        if a.perceived is None:
            return False, "nothing perceived to pick"
        table = self.scene.tables[st.table]
        obj = self.catalog.get(a.item)
        tried = []
        res = None
        shifts = self._pick_shifts(a, table, obj)
        for k, shift in enumerate(shifts):
            if res is not None and not _map_blocked(res.reason):
                break
            if k:
                self._undock()
            ok, why = self._dock_and_look(st, a, table, shift)
            if not ok:
                return False, why
            tried.append(shift)
            if not self._seen_close and k + 1 < len(shifts):
                self._say(f"the {a.item} is hidden from here; docking beside it instead")
                continue
            attempt = PickTry(frame=a.frame, perceived=a.perceived)
            a.tries.append(attempt)
            # its own voxels must not block its fingers (what stands beside it stays in the map)
            self.omap.clear_object(a.perceived, _bound_radius(obj), obj.size[2])
            res = pick(self.robot, self.ps, obj, a.perceived, a.perceived_yaw, table.size[2], self.rng, label=a.item,
                       on_closed=lambda: self._stamp_closed(a, attempt), omap=self.omap, arm=self.arm)
            if res.grasp is not None:
                a.grasp_axis, a.grasp_approach = grasp_axis(res.grasp), "top"
            self._say(f"pick {a.item}: {'ok' if res.ok else res.reason}"
                      + (f" (fingers {res.width * 100:.1f} cm apart, {a.grasp_axis} grasp)" if res.ok else ""))
            if res.ok or not _map_blocked(res.reason):
                break
        if res is None:
            return False, f"the {a.item} was hidden from {len(tried)} base poses"
        if not res.ok:
            if res.reason.startswith("grasp not verified"):
                raise Retry("empty pick", f"pick came up empty ({res.reason})", st.table)
            if _map_blocked(res.reason) and len(tried) > 1:
                last = res.reason.split(f"no collision-free grasp of the {a.item}")[-1].strip(" :()")
                return False, (f"no collision-free grasp of the {a.item} from {len(tried)} base poses"
                               + (f" (last: {last})" if last else ""))
            return False, res.reason
        a.grasp = res.grasp
        self._undock()
        return True, ""

    def _pick_shifts(self, a: ObjectReport, table, obj) -> list[float]:
        """Where to dock for the pick: straight in front of the object first, then beside it
        (PICK_SHIFT either way along the table edge), the side from which its own map says
        the line of sight to the object is clearer first."""
        from breakfast_cli.robot.views import sight_blocked

        bx, by, byaw = self.robot.base_pose()
        eye = self.robot.nominal_camera_pose()[0]
        c, s_ = math.cos(byaw), math.sin(byaw)
        ex, ey = eye[0] - bx, eye[1] - by
        rel = (c * ex + s_ * ey, -s_ * ex + c * ey, eye[2])  # the camera in the base frame (about)
        yaw = table.approach[2]
        target = (a.perceived[0], a.perceived[1], a.perceived[2] + obj.size[2] / 2 - 0.01)
        scored = []
        for shift in (PICK_SHIFT, -PICK_SHIFT):
            work, _ = self.nav.work_pose(table, (a.perceived[0] - math.sin(yaw) * shift,
                                                 a.perceived[1] + math.cos(yaw) * shift))
            cw, sw = math.cos(work[2]), math.sin(work[2])
            e = (work[0] + cw * rel[0] - sw * rel[1], work[1] + sw * rel[0] + cw * rel[1], rel[2])
            scored.append((sight_blocked(self.omap, e, target), shift))
        return [0.0] + [sh for _, sh in sorted(scored)]

    def _dock_and_look(self, st: Step, a: ObjectReport, table, shift: float) -> tuple[bool, str]:
        """Dock in front of the perceived object (`shift` metres to one side of it along the
        table edge, so the arm reaches round what stands in front of it) and take the close
        look; a look-alike caught there sends it back to look again (once)."""
        for _ in range(2):
            if self._stage is None:
                ax, ay, yaw = table.approach
                target = (a.perceived[0] - math.sin(yaw) * shift, a.perceived[1] + math.cos(yaw) * shift)
                ok, why = self._dock_at(table, target)
                if not ok:
                    return False, why
            if self._look_closer(a, table):
                return True, ""
            self._undock()
            ok, why = self._look(Step("look", object=a.item, table=st.table), a)
            if not ok:
                return False, why
        return False, f"the {a.item} could not be told from its look-alike before the grasp"

    def _look_closer(self, a: ObjectReport, table) -> bool:
        """Docked, look again at the object from close by at 640x480; keep the nearer view's
        estimate.  False when the close look sees one of its look-alikes where the object was
        thought to be and not the object itself (that place is then passed over)."""
        from breakfast_cli.robot.views import FUSE_RADIUS, lookalikes

        self.robot.look_at(a.perceived)
        st = Step("look", object=a.item, table=table.name)
        frame, dets = self._take_view(st, a, 99, mode="vga")
        near = [d for d in dets if d.position is not None and math.dist(d.position[:2], a.perceived[:2]) < REFINE_RADIUS]
        mine = [d for d in near if d.label == a.item]
        rivals = set(lookalikes(self.catalog, a.item))
        # a look-alike at the very place it was seen (not its neighbour a hand's width away)
        other = [d for d in near if d.label in rivals and math.dist(d.position[:2], a.perceived[:2]) < FUSE_RADIUS]
        same = [d for d in mine if math.dist(d.position[:2], a.perceived[:2]) < FUSE_RADIUS]
        if other and (not same or max(d.score for d in other) - max(d.score for d in same) > CLOSE_MARGIN):
            o = max(other, key=lambda d: d.score)
            self._say(f"look closer: that is the {o.label}, not the {a.item} (score {o.score:.2f}); looking again")
            a._rejected = getattr(a, "_rejected", []) + [a.perceived]
            self.lookalike_catches += 1
            return False
        self._seen_close = bool(mine)
        if not mine:
            self._say(f"look closer: {a.item} not seen again; keeping the first estimate")
            return True
        d = min(mine, key=lambda d: math.dist(d.position[:2], a.perceived[:2]))
        self.use_detection(a, frame, d, table.size[2])
        self._say(f"look closer: {a.item} at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}, {a.perceived[2]:.3f})")
        return True

    def _stamp_closed(self, a: ObjectReport, attempt: PickTry) -> None:
        attempt.closed_tag = f"closed:{a.item}:{len(a.tries)}"
        self.hw.stamp(attempt.closed_tag)

    # -- place -----------------------------------------------------------------------------
    def place(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        from breakfast_cli.robot.grasping import place, retreat

        if a.grasp is None:
            return False, "nothing in the hand to place"
        attempt = a.tries[-1] if a.tries else PickTry()
        if not self.robot.holding():
            attempt.dropped = True
            raise Retry("drop", f"the {a.item} is no longer in the hand")
        table = self.scene.tables[st.table]
        slot_xy = table.to_world(table.slots[st.slot])
        ok, why = self._dock_at(table, slot_xy)
        if not ok:
            return False, why
        if st.table not in self.measured_tables:  # the slot moves with the table as measured
            self._measure_table(st.table)
            table = self.scene.tables[st.table]
            slot_xy = table.to_world(table.slots[st.slot])
        for label, (xyz, obj) in self.placed.items():
            self.ps.add(label, obj, xyz)
        obj = self.catalog.get(a.item)
        self.localiser.correct_now(self.robot.hw)

        def released():
            attempt.release_tag = f"release:{a.item}:{len(a.tries)}"
            self.hw.stamp(attempt.release_tag)
            self._belief_check(attempt.release_tag, "place")

        res = place(self.robot, self.ps, obj, a.grasp, slot_xy, table.size[2], self.rng, on_release=released,
                    omap=self.omap, arm=self.arm)
        self._say(f"place {a.item} at slot {st.slot}: {'ok' if res.ok else res.reason}")
        if not res.ok:
            return False, res.reason
        self.placed[a.item] = ((slot_xy[0], slot_xy[1], table.size[2] + obj.size[2] / 2), obj)
        self.ps.add(a.item, obj, self.placed[a.item][0])  # the arm must not sweep it over on the way out
        retreat(self.robot, self.ps, self.rng, omap=self.omap, arm=self.arm)
        if self.recovery:
            self._verify_set_down(a, table, slot_xy)
        self._undock()
        return True, ""

    def _verify_set_down(self, a: ObjectReport, table, slot_xy) -> None:
        """Look at what was just set down; raise Retry when the camera sees it lying or off its slot."""
        obj = self.catalog.get(a.item)
        top = table.size[2]
        self.robot.look_at((slot_xy[0], slot_xy[1], top + obj.size[2] / 2))
        frame, dets = self._take_view(Step("look", object=a.item, table=table.name), a, 98, mode="vga")
        mine = [d for d in dets if d.label == a.item and d.position is not None]
        if not mine:
            self._say(f"check: the {a.item} is not in view at its slot; leaving it")
            return
        d = min(mine, key=lambda d: math.dist(d.position[:2], slot_xy))
        off = math.dist(d.position[:2], slot_xy)
        lying = obj.shape != "sphere" and abs(d.position[2] - (top + obj.size[2] / 2)) > UPRIGHT_Z_TOL
        self._say(f"check: {a.item} seen {off * 100:.1f} cm from its slot" + (", lying" if lying else ""))
        if off > SLOT_TOL or lying:
            raise Retry("bad set-down", f"the {a.item} is {'lying' if lying else 'off its slot'} "
                                         f"({off * 100:.1f} cm away)")

    # -- the user's part ---------------------------------------------------------------------
    def ask_user(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """The user carries a non-graspable object to its slot (their hands, not the robot's)."""
        a.user_fetch = True
        self.hw.ask_user(a.item, st.slot)
        self._say(f"asked the user to bring the {a.item}")
        return True, ""

    # -- pictures ----------------------------------------------------------------------------
    def _capture_look(self, frame, dets, item, k) -> None:
        import cv2

        from breakfast_cli.perception.observe import annotate

        self.captures.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(self.captures / f"look-{len(self.log):03d}-{item}-{k + 1}.png"), annotate(frame.rgb, dets))


def _map_blocked(reason: str) -> bool:
    """A pick that failed before moving because the way in was not free (worth another base pose)."""
    return reason.startswith(("no collision-free", "no arm path", "no straight descent"))


def _bound_radius(obj) -> float:
    """The radius of an upright cylinder round a catalog object, whatever its yaw."""
    return math.hypot(obj.size[0], obj.size[1]) / 2 if obj.shape == "box" else min(obj.size[:2]) / 2


def object_tasks(steps: list[Step], catalog: Catalog) -> list[tuple[ObjectReport, list[Step]]]:
    """The planner's steps grouped by object, in order: the navigate before a look or a place
    belongs to the object that follows it.  Each object is run (and fails) on its own."""
    reports: dict[str, ObjectReport] = {}
    pending: list[Step] = []
    tasks: list[tuple[ObjectReport, list[Step]]] = []
    for st in steps:
        if st.object is None:
            pending.append(st)
            continue
        if st.object not in reports:
            reports[st.object] = ObjectReport(st.object, graspable=catalog.get(st.object).graspable)
            tasks.append((reports[st.object], []))
        task = next(t for t in tasks if t[0].item == st.object)
        task[1].extend(pending + [st])
        pending = []
    return tasks
