"""BreakfastEnv: the robot lays a requested breakfast, one task-level action per step.

    env = BreakfastEnv(robot="realistic" | "ideal", household=None | "tidy" | "cluttered",
                       recovery=True, robot_seed=0, camera="qvga" | "vga", max_steps=100,
                       render_mode=None | "rgb_array", catalog=None, scene=None, detect=None,
                       camera_correction=None)
    obs, info = env.reset(seed=S, options={"breakfast": ["milk", "cup"]})   # or a seeded random request
    obs, reward, terminated, truncated, info = env.step(action)
    env.unwrapped.plan   # the task planner's Steps for the request (what PlannerAgent replays)

As in `serve --sim`, the world runs in a driver process of its own (breakfast_cli.sessions.
world_process) and the environment's process is the mind's: the robot's mind (the Executor)
works from its site (the household's, sim_scenes/sites/, as its owner made it) over a port onto
its Hardware, and the scene file is loaded only in the world's process (unless the caller hands
a Scene).  ``env.scene`` is the house as the mind knows it (the site's marked tables and what
each holds).  Each action is one
of the executor's own task-level methods (navigate, look, pick, place, ask_user), so the robot
acts exactly as in `serve --sim`: same seed, same world, same sensor noise.  The observation
is only what the robot's sensors and estimates give (breakfast_cli.env.layout); the head
image is rendered after every action from the robot's camera, on a noise stream of its own
so that watching does not change what the robot's own frames see.

Reward: the change in the number of requested objects the scorer (breakfast_cli.world.
scoring, ground truth, world side) finds delivered, so an episode's rewards sum to the
objects correctly on the table at its end: computed from the world's truth, as rewards in
simulators are.  info["objects"] at every step is only what the robot itself knows of each
requested object (believed set, attempts, its note, what it noticed).  The scorer's outcome
comes only when the episode terminates or is truncated: info["evaluation"] ({"correct",
"objects": per-object PE/ME/GE, pose errors, delivered}) and info["outcome"], the JSON that
`serve --sim` prints (its "correct", "objects", "sim_seconds", "robot"; wall_seconds is the
episode's wall time).

Episode: reset builds the seeded household and robot (world seed = the reset seed, as
`serve --sim --seed`; without a seed one is drawn from the env's generator).  Terminated
when the robot says done or believes everything requested is set (placed by it or brought
by the user); truncated after max_steps actions.  At the end the robot rests 0.5 s and the
setup is scored, as Executor.execute ends.

The executor's conventions carry over: the drive to the dining table is folded into the
place that follows it (any other next action drives to the table's approach first); an
action that fails opens the hand and backs off to the driving posture, and ends the robot's
attempt at its object (the object's time budget, OBJECT_SIM_BUDGET, restarts for the next);
a failure is noted on the object acted on (for a drive: the object in hand, else the one
being worked on, else the next requested one not yet done).  With recovery on, the robot
checks what it set down with its camera, and what it noticed (an empty pick, a drop, a bad
set-down) comes back in info["noticed"]; retrying is the agent's choice, and a pick after
one counts as a further attempt with that recovery.
"""

from __future__ import annotations

import contextlib
import time

import gymnasium
import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.env.layout import MAX_DETECTIONS, Layout
from breakfast_cli.planning.planner import Step

CAMERAS = ("qvga", "vga")
REQUEST_SIZES = (1, 5)  # a random request holds this many objects (the paper's breakfasts: 2-5)
MAX_ENV_SEED = 2**31 - 1


class BreakfastEnv(gymnasium.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, robot: str = "realistic", household: str | None = None, recovery: bool = True,
                 robot_seed: int = 0, camera: str = "qvga", max_steps: int = 100, render_mode: str | None = None,
                 catalog=None, scene=None, detect=None, camera_correction: dict | None = None):
        from breakfast_cli.house.catalog import load_catalog
        from breakfast_cli.house.resources import DEFAULT_SCENE
        from breakfast_cli.house.scene import load_scene
        from breakfast_cli.house.site import shipped_site
        from breakfast_cli.sessions.app_state import check_robot_seed
        from breakfast_cli.sessions.episode import check_robot

        check_robot(robot)
        check_robot_seed(robot_seed)
        if camera not in CAMERAS:
            raise BreakfastError(f"unknown camera mode '{camera}' (choices: {', '.join(CAMERAS)})")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise BreakfastError(f"max_steps must be a positive integer (got {max_steps!r})")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise BreakfastError(f"unknown render_mode '{render_mode}' (choices: rgb_array)")
        if household is not None and scene is not None:
            raise BreakfastError("give household or scene, not both")
        self.catalog = catalog or load_catalog()
        self._world_scene, self._scene_path, self.site = scene, None, None
        if scene is None:  # a shipped household: the mind gets its site; only the world reads the scene
            self._scene_path = _household_path(household) or DEFAULT_SCENE
            self.site = shipped_site(self._scene_path)
            if self.site is None:
                self._world_scene = scene = load_scene(self._scene_path, catalog=self.catalog)
        self.scene = self.site.mind_scene() if self.site is not None else scene
        self.robot, self.recovery, self.robot_seed = robot, bool(recovery), int(robot_seed)
        self.camera, self.max_steps, self.render_mode = camera, max_steps, render_mode
        self.camera_correction = camera_correction
        self._detect = detect
        self.layout = Layout.of(self.catalog, self.scene, camera)
        self.action_space = self.layout.action_space()
        self.observation_space = self.layout.observation_space()
        self._stack: contextlib.ExitStack | None = None
        self._obs = None
        self.plan: list[Step] = []

    # -- episode ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        from breakfast_cli.planning.planner import plan
        from breakfast_cli.robot.estimator import make_localiser
        from breakfast_cli.robot.executor import Executor, object_tasks
        from breakfast_cli.sessions.episode import close_executor, default_detector, robot_info
        from breakfast_cli.sessions.world_process import WorldProcess

        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"breakfast"})
        if unknown:
            raise BreakfastError(f"unknown reset option '{unknown[0]}' (options: breakfast)")
        items = options.get("breakfast")
        if items is None:
            items = self._random_request()
        elif isinstance(items, str):
            raise BreakfastError("options['breakfast'] is a list of object names, not one string")
        items = list(self.catalog.canonical(items))
        steps = plan(items, self.catalog, self.scene)  # bad requests fail here, before any world is built
        self._close_world()
        self._detect = self._detect or default_detector(self.catalog)
        self.world_seed = int(seed) if seed is not None else int(self.np_random.integers(0, MAX_ENV_SEED))
        self.items, self.plan = items, steps
        w0, self._c0 = time.monotonic(), time.thread_time()
        self._stack = contextlib.ExitStack()
        self.world = wp = self._stack.enter_context(WorldProcess())  # the world's driver: the truth is there
        correction = self.camera_correction if self.robot == "realistic" else None
        info = robot_info(self._scene_path or self._world_scene.source, self.robot, self.robot_seed, self.recovery,
                          correction is not None)
        told, site = wp.setup(scene=self._world_scene, scene_path=None if self._scene_path is None else
                              str(self._scene_path), catalog=self.catalog, seed=self.world_seed, robot=self.robot,
                              robot_seed=self.robot_seed, start=None, captures=None, video=None, record=None,
                              info=info, site=self.site)
        house = site.mind_scene()
        try:
            self.ex = Executor(wp.port, house, self.catalog, self._detect,
                               make_localiser(self.robot, house, told, self.world_seed, grid=site.occupancy()),
                               seed=self.world_seed, recovery=self.recovery, camera_correction=correction)
        except BaseException:
            wp.port.close()
            raise
        self._stack.callback(close_executor, self.ex)
        # the robot's own record of each requested object, with the slot and source table its
        # plan gives it (as Executor._run_object sets them), in the plan's order
        self._reports = {}
        for a, task in object_tasks(steps, self.catalog):
            for st in task:
                a.slot = st.slot if st.slot is not None else a.slot
                a.source_table = st.table if st.action in ("look", "pick") else a.source_table
            a.attempts = 1 if a.graspable else 0
            self._reports[a.item] = a
        self._extra = {}  # reports for unrequested objects it handles
        self._s0, self._w0 = self.ex.robot.sim_time, w0
        self._task_t0, self._task_cpu = self._s0, 0.0
        self._current = None  # the object being worked on
        self._ended: set[str] = set()  # requested objects whose attempt ended (set, brought or failed)
        self._set: set[str] = set()  # requested objects it believes are set (placed by it or the user)
        self._slots: set[int] = set()
        self._noticed: dict[str, str] = {}
        self._holding = None
        self._at = None
        self._pending = None  # a drive to the dining table, folded into a following place
        self._view = None
        self._dets: list = []
        self._steps, self._last_ok, self._over = 0, True, False
        self.result = None
        self._delivered = sum(o["delivered"] for o in self._outcomes())
        self._obs = self._observe()
        return self._obs, {"breakfast": list(items), "plan": [s.to_json() for s in steps],
                           "world_seed": self.world_seed, "objects": self._beliefs()}

    def step(self, action):
        if self._stack is None or self._over:
            raise BreakfastError("the episode is over (or never began): call reset()")
        verb, target, slot = self.layout.decode(action)
        self._steps += 1
        done = self._act(verb, target, slot)
        ok, why, noticed, invalid, what = done
        self._last_ok = ok
        terminated = verb == "done" or all(i in self._set for i in self.items)
        truncated = not terminated and self._steps >= self.max_steps
        if terminated or truncated:
            self._finish()
        outcomes = self._outcomes()
        delivered = sum(o["delivered"] for o in outcomes)
        reward = float(delivered - self._delivered)
        self._delivered = delivered
        self._obs = self._observe()
        info = {"action": what, "ok": ok, "why": why, "noticed": noticed, "invalid": invalid,
                "sim_time": round(self.ex.robot.sim_time - self._s0, 3), "objects": self._beliefs()}
        if self.result is not None:  # the scorer's truth, once the episode is over
            info["outcome"] = self.result.to_json()
            info["evaluation"] = {"correct": self.result.correct, "objects": outcomes}
        return self._obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array" and self._obs is not None:
            return self._obs["rgb"].copy()
        return None

    def close(self):
        self._close_world()
        super().close()

    def _close_world(self) -> None:
        if self._stack is not None:
            self._stack.close()
            self._stack = None

    def _random_request(self) -> list[str]:
        on_tables = [n for n in self.catalog.names if n in self.scene.objects]
        hi = min(REQUEST_SIZES[1], len(on_tables), len(self.scene.dining.slots))
        n = int(self.np_random.integers(REQUEST_SIZES[0], hi + 1))
        return [on_tables[i] for i in sorted(self.np_random.choice(len(on_tables), size=n, replace=False))]

    # -- acting ----------------------------------------------------------------------------
    def _act(self, verb: str, target: int, slot: int):
        """(ok, why, noticed kind, invalid, what was done) for one action."""
        lay = self.layout
        if verb == "done":
            ok, why, noticed = self._flush()
            return ok, why, noticed, False, "say the table is laid"
        if verb == "navigate":
            if not 0 <= target < len(lay.tables):
                return self._invalid(f"no table {target} (tables 0..{len(lay.tables) - 1})")
            table = lay.tables[target]
            ok, why, noticed = self._flush()
            st = Step("navigate", table=table)
            if ok:
                a = self._attention()
                if table == lay.dining:  # the executor's fold: the place that may follow drives to its slot
                    ok, why, noticed = self._run(st, a, nxt=Step("place", table=table))
                    self._pending = st if ok else None
                else:
                    ok, why, noticed = self._run(st, a)
            self._at = table if ok else None
            self._view, self._dets = None, []
            return ok, why, noticed, False, st.describe()
        if verb in ("look", "ask_user"):
            if not 0 <= target < len(lay.objects):
                return self._invalid(f"no object {target} in the catalog (0..{len(lay.objects) - 1})")
            item = lay.objects[target]
            if verb == "look":
                return self._look(item)
            return self._ask_user(item, slot)
        if verb == "pick":
            return self._pick(target)
        if verb == "place":
            return self._place(slot)
        raise AssertionError(verb)

    def _look(self, item: str):
        if self._at is None:
            return self._invalid("not at a table: navigate first")
        ok, why, noticed = self._flush()
        st = Step("look", object=item, table=self._at)
        if ok:
            a = self._report(item)
            self._current = self._current if self._holding else item
            self.ex.last_view = None
            ok, why, noticed = self._run(st, a)
            view = self.ex.last_view
            if view is not None:
                self._view = view
                dets = [d for d in view.detections if d.position is not None and d.label in self.catalog]
                self._dets = sorted(dets, key=lambda d: -d.score)[:MAX_DETECTIONS]  # stable: ties keep order
        return ok, why, noticed, False, st.describe()

    def _pick(self, k: int):
        if self._holding is not None:
            return self._invalid(f"the hand already holds the {self._holding}")
        if not 0 <= k < len(self._dets):
            return self._invalid(f"no detection {k} from the last look ({len(self._dets)} there)")
        d, view = self._dets[k], self._view
        if not self.catalog.get(d.label).graspable:
            return self._invalid(f"the {d.label} is not graspable (ask the user)")
        ok, why, noticed = self._flush()
        st = Step("pick", object=d.label, table=view.table)
        if ok:
            a = self._report(d.label)
            if a.tries:  # picking it again: a further attempt, after what the robot noticed if anything
                a.attempts += 1
                if d.label in self._noticed:
                    a.recoveries.append(self._noticed.pop(d.label))
            if d is not view.chosen or a.perceived is None or a.frame != view.frame.index:
                self.ex.use_detection(a, view.frame, d, self.scene.tables[view.table].size[2])
            a.source_table = view.table
            self._current = d.label
            ok, why, noticed = self._run(st, a)
            if ok:
                self._holding = d.label
                self._set.discard(d.label)
                self._view, self._dets = None, []
        return ok, why, noticed, False, st.describe()

    def _place(self, slot: int):
        if self._holding is None:
            return self._invalid("nothing in the hand to place")
        item, dining = self._holding, self.layout.dining
        self._pending = None  # a drive to the dining table becomes the place's own drive to the slot
        a = self._report(item)
        a.slot = slot
        st = Step("place", object=item, table=dining, slot=slot)
        ok, why, noticed = self._run(st, a)
        self._holding = None
        if ok:
            self._set.add(item)
            self._slots.add(slot)
            a.failed = ""
        return ok, why, noticed, False, st.describe()

    def _ask_user(self, item: str, slot: int):
        if self.catalog.get(item).graspable:
            return self._invalid(f"the user brings only what the robot cannot grasp (the {item} it can)")
        if item not in self.scene.objects:
            return self._invalid(f"there is no {item} in this household")
        ok, why, noticed = self._flush()
        st = Step("ask_user", object=item, table=self.scene.table_of(item).name, slot=slot)
        if ok:
            a = self._report(item)
            a.slot = slot
            ok, why, noticed = self._run(st, a)
            if ok:
                self._set.add(item)
                self._slots.add(slot)
                a.failed = ""
        return ok, why, noticed, False, st.describe()

    def _invalid(self, why: str):
        return False, why, None, True, "nothing (invalid action)"

    def _flush(self):
        """Drive a folded drive to the dining table now: the next action is not a place."""
        if self._pending is None:
            return True, "", None
        st, self._pending = self._pending, None
        ok, why, noticed = self._run(st, self._attention())
        if not ok:
            self._at = None
        return ok, why, noticed

    def _run(self, st: Step, a, nxt: Step | None = None):
        """One executor step under the current task's budget; a failure ends the task."""
        # the object's budget counts the CPU time spent acting, not the agent's time between steps
        clock = self.ex.budget_clock
        self.ex.start_object(a, self._task_t0, clock() - self._task_cpu)
        w = clock()
        ok, why, noticed = self.ex.try_step(st, a, nxt)
        if not ok:
            self.ex.fail(a, st.action, why)
            if noticed is not None:
                self.ex.forget_attempt(a, noticed.kind)
                self._noticed[a.item] = noticed.kind
        self._task_cpu += clock() - w
        if not ok or (st.action in ("place", "ask_user")):
            if a.item in self._reports:
                self._ended.add(a.item)
            self._current = None
            self._task_t0, self._task_cpu = self.ex.robot.sim_time, 0.0
        return ok, why, None if noticed is None else noticed.kind

    def _attention(self):
        """The object a drive is for: in the hand, being worked on, or the next requested one."""
        for item in (self._holding, self._current):
            if item is not None:
                return self._report(item)
        for item, a in self._reports.items():
            if item not in self._ended:
                return a
        return self._report(next(iter(self._reports)))

    def _report(self, item: str):
        from breakfast_cli.robot.executor import ObjectReport

        if item in self._reports:
            return self._reports[item]
        if item not in self._extra:
            self._extra[item] = ObjectReport(item, graspable=self.catalog.get(item).graspable, attempts=1)
        return self._extra[item]

    def _finish(self) -> None:
        report = self.ex.finish(list(self._reports.values()), self._s0, self._w0)
        wp = self.world
        self.result = wp.score(report)  # scored in the world's process, against its truth
        self.result.wall_seconds = time.monotonic() - self._w0
        # this thread's CPU since reset (the agent's own thinking included) and the world's process
        self.result.round_trips = wp.round_trips
        self.result.port_cpu_seconds = (self.result.port_cpu_seconds or 0.0) + wp.port_cpu_seconds
        self.result.mind_cpu_seconds = time.thread_time() - self._c0
        self.result.hardware_cpu_seconds = self.result.world_cpu_seconds
        self.result.cpu_seconds = self.result.mind_cpu_seconds + self.result.world_cpu_seconds
        self._over = True

    # -- scoring and sensing ---------------------------------------------------------------
    def _beliefs(self) -> list[dict]:
        """What the robot itself knows of each requested object (info["objects"] at every step)."""
        return [{"item": a.item, "believed_set": a.item in self._set, "ended": a.item in self._ended,
                 "attempts": a.attempts, "user_fetch": a.user_fetch, "note": a.failed,
                 "noticed": self._noticed.get(a.item)} for a in self._reports.values()]

    def _outcomes(self) -> list[dict]:
        """Every requested object's outcome as the scorer sees it now (world side: the reward;
        an agent gets it only in info["evaluation"] at the end)."""
        if self.result is not None:
            return [o.to_json() for o in self.result.objects]
        believed = {c["tag"]: c["base"] for c in self.ex.checks}
        return self.world.score_objects(self._reports.values(), believed)

    def _head_view(self):
        """The head camera now, rendered apart from the robot's own frames (its own noise
        stream, not counted, not logged), so observing changes nothing the robot does."""
        return self.world.head_view([self.world_seed, 0x0B5E, self._steps], self.camera)

    def _observe(self) -> dict:
        from breakfast_cli.body.camera import MAX_RANGE

        lay, hw = self.layout, self.ex.hw
        frame = self._head_view()
        enc = hw.encoders(["head_pan", "head_tilt", "torso_lift"])
        k, c = MAX_DETECTIONS, len(lay.objects)
        labels = np.full(k, c, dtype=np.int64)
        scores = np.zeros(k, dtype=np.float32)
        xyz = np.zeros((k, 3), dtype=np.float32)
        for i, d in enumerate(self._dets):
            labels[i] = self.catalog.index(d.label)
            scores[i] = min(max(float(d.score), 0.0), 1.0)
            xyz[i] = d.position
        request = np.zeros(c, dtype=np.int8)
        request[[self.catalog.index(i) for i in self.items]] = 1
        slots = np.zeros(lay.slots, dtype=np.int8)
        slots[[s for s in self._slots if 0 <= s < lay.slots]] = 1
        return {
            "rgb": frame.rgb,
            "depth": np.clip(frame.depth, 0.0, MAX_RANGE).astype(np.float32),
            "base": np.asarray(self.ex.robot.base_pose(), dtype=np.float32),
            "joints": np.array([enc["head_pan"], enc["head_tilt"], enc["torso_lift"]], dtype=np.float32),
            "gripper": np.array([min(max(hw.gripper_width(), 0.0), 1.0)], dtype=np.float32),
            "holding": int(self.ex.robot.holding()),
            "table": lay.table_index(self._at),
            "det_label": labels,
            "det_score": scores,
            "det_xyz": xyz,
            "request": request,
            "slots": slots,
            "last_ok": int(self._last_ok),
        }


def _household_path(household: str | None):
    if household is None:
        return None
    from breakfast_cli.house.household import households

    named = households()
    if household not in named:
        raise BreakfastError(f"unknown household '{household}' (choices: {', '.join(named)})")
    return named[household]
