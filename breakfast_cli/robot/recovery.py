"""The executor's recovery: note a failure, back off, and decide where to restart after
something the robot noticed (an empty pick, a drop, a bad set-down), as the paper's own
Fetch code retried failed picks, bounded by MAX_RETRIES and the object's budget.

A mixin of robot.executor.Executor (its state: hw, ps, omap, arm, rng, scene, placed, log).
"""

from __future__ import annotations

from breakfast_cli.planning.planner import Step
from breakfast_cli.robot.attempt import ObjectReport, Retry

MAX_RETRIES = 2  # recovery attempts per object beyond the first


class Recovery:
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
            self.forget_place(self.scene.dining.name, (self.placed.get(a.item) or (None,))[0])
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
