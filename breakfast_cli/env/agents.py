"""Scripted policies for BreakfastEnv: replay the task planner's steps, or act at random.

    agent = PlannerAgent(env)              # after env.reset(...)
    action = agent.act(obs, info)          # until it says done
    agent = RandomAgent(env, seed=0)       # random meaningful actions (never "done")

It does what Executor.execute does with recovery off (`serve --sim --no-recovery`): the
plan's steps grouped by object (the drive before a look or a place belongs to the object
after it), an object's remaining steps dropped once one of them fails, then "done".  A pick
takes the most confident detection of the wanted object in the look's view, the one the
look itself chose.  So for the same seed and request it reaches the same outcome, object by
object, as `serve --sim --no-recovery` (tests/test_env.py).  It does not replay the
executor's retries: with recovery on, serve --sim retries inside one step of its own.
"""

from __future__ import annotations

from breakfast_cli.robot.executor import object_tasks


class PlannerAgent:
    def __init__(self, env):
        self.env = env.unwrapped
        self.layout = self.env.layout
        self._tasks = [list(steps) for _, steps in object_tasks(self.env.plan, self.env.catalog)]
        self._last = None  # the step whose outcome the next call learns

    def act(self, obs, info) -> object:
        lay = self.layout
        if self._last is not None and not info.get("ok", True):
            self._tasks.pop(0)  # that object failed: the executor moves on to the next
        elif self._last is not None:
            self._tasks[0].pop(0)
            if not self._tasks[0]:
                self._tasks.pop(0)
        if not self._tasks:
            self._last = None
            return lay.action("done")
        st = self._last = self._tasks[0][0]
        if st.action == "navigate":
            return lay.action("navigate", lay.tables.index(st.table))
        if st.action == "look":
            return lay.action("look", lay.objects.index(st.object))
        if st.action == "pick":
            return lay.action("pick", self._detection_of(obs, st.object))
        if st.action == "place":
            return lay.action("place", 0, st.slot)
        return lay.action("ask_user", lay.objects.index(st.object), st.slot)

    def _detection_of(self, obs, item: str) -> int:
        """The first (most confident) detection labelled `item`."""
        label = self.layout.objects.index(item)
        for k, v in enumerate(obs["det_label"]):
            if int(v) == label:
                return k
        return 0


class RandomAgent:
    """Uniform over meaningful actions (a baseline that acts, unlike action_space.sample(),
    most of whose targets are out of range for their verb): a random verb but "done", a
    random table, requested object, detection of the last look, or slot.  Seeded."""

    def __init__(self, env, seed: int = 0):
        import numpy as np

        self.layout = env.unwrapped.layout
        self.rng = np.random.default_rng(seed)

    def act(self, obs, info) -> object:
        lay, rng = self.layout, self.rng
        verb = ("navigate", "look", "pick", "place", "ask_user")[int(rng.integers(5))]
        slot = int(rng.integers(lay.slots))
        if verb == "navigate":
            return lay.action(verb, int(rng.integers(len(lay.tables))))
        if verb == "pick":
            seen = int((obs["det_label"] < len(lay.objects)).sum())
            return lay.action(verb, int(rng.integers(max(seen, 1))))
        if verb == "place":
            return lay.action(verb, 0, slot)
        wanted = [i for i, v in enumerate(obs["request"]) if v]
        return lay.action(verb, int(rng.choice(wanted)), slot)
