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

import time

import numpy as np

from breakfast_cli.house.catalog import Catalog
from breakfast_cli.house.scene import Scene
from breakfast_cli.planning.planner import Step
from breakfast_cli.robot.attempt import (  # noqa: F401 - the executor's public names
    OBJECT_CPU_BUDGET, OBJECT_SIM_BUDGET, LookView, ObjectReport, OutOfBudget, PickTry, Retry, RobotReport,
    budget_clock)
from breakfast_cli.robot.looking import (  # noqa: F401
    BASE_VIEW_PANS, CLOSE_MARGIN, LOOK_PANS, LOOK_TILTS, MAX_BASE_VIEWS, MAX_LOOKS, REFINE_RADIUS, SCAN_MODE, Looking)
from breakfast_cli.robot.picking import PICK_SHIFT, Picking  # noqa: F401
from breakfast_cli.robot.placing import SLOT_TOL, UPRIGHT_Z_TOL, Placing  # noqa: F401
from breakfast_cli.robot.recovery import MAX_RETRIES, Recovery  # noqa: F401

TIME_STEP = 1.0 / 120.0  # physics step while the robot works (grasps hold as at 240 Hz)


class Executor(Looking, Picking, Placing, Recovery):
    """The run of one setup; its jobs in robot/looking.py, picking.py, placing.py, recovery.py."""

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
        # a detector that can answer "none of mine" does so: identity is weighed against it
        from breakfast_cli.perception.detection import enable_open_set

        self.detect, self.open_set = enable_open_set(detect)
        self.localiser = localiser
        self.nav = Navigator(scene)
        self.ps = PlanningScene(self.robot.client, self.robot.model.static)
        from breakfast_cli.robot.clearance import ArmVolume
        from breakfast_cli.robot.occupancy import ObstacleMap

        self.omap = ObstacleMap(scene)  # what its depth saw on the tables (robot/occupancy.py)
        self.arm = ArmVolume(self.robot)
        self._seen_close = True  # whether the latest close look saw the object again
        self._lookviews: dict[int, LookView] = {}  # the current look's views by number
        self._side_views: dict[int, tuple] = {}  # view -> the base pose on another side of the table
        # its object map: per table, every view's detections fused (robot/views.FusedDetections),
        # kept across looks and attempts of the setup; views numbered over the whole setup
        self.object_maps: dict = {}
        self.view_id = 0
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

    # -- the user's part ---------------------------------------------------------------------
    def ask_user(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """The user carries a non-graspable object to its slot (their hands, not the robot's)."""
        a.user_fetch = True
        a.believed_delivered = True  # the user's hands, not its own: it trusts them
        self.hw.ask_user(a.item, st.slot)
        self._say(f"asked the user to bring the {a.item}")
        return True, ""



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
