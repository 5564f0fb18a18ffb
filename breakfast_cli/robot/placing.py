"""The executor's placing: dock at the dining slot, set the object down, retreat, and check
with its own camera what it set down.

A mixin of robot.executor.Executor.
"""

from __future__ import annotations

import math

from breakfast_cli.robot.attempt import ObjectReport, PickTry, Retry
from breakfast_cli.planning.planner import Step

SLOT_TOL = 0.05  # the robot's own check of a set-down uses the scorer's tolerance
UPRIGHT_Z_TOL = 0.025  # a set-down object whose centre sits this far from its upright height lies


class Placing:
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
