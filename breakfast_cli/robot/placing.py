"""The executor's placing: dock at the dining slot, set the object down, retreat, and check
with its own camera what it set down.

A mixin of robot.executor.Executor.
"""

from __future__ import annotations

import math

from breakfast_cli.perception.detection import UNKNOWN
from breakfast_cli.planning.planner import Step
from breakfast_cli.robot.attempt import UNKNOWN_LOOKALIKE, ObjectReport, PickTry, Retry

SLOT_TOL = 0.05  # the robot's own check of a set-down uses the scorer's tolerance ...
# ... less its own error: seen within this of the limit, it cannot tell the object is at its
# slot (the 640x480 look's p95 position error, 1.1 cm, docs/perception.md's `perception
# eval`), so it sets it down again, or (without recovery) does not believe it laid
CHECK_ERROR = 0.011
UPRIGHT_Z_TOL = 0.025  # a set-down object whose centre sits this far from its upright height lies
CHECK_PAN, CHECK_TILT = 0.12, 0.25  # rad: the check's second head pose beside the first
SEARCH_PANS = (0.0, -0.45, 0.45)  # head pans over the whole table when it is not at its slot
SEARCH_MODE = "qvga"  # the search's frames (enough to find it; the slot's are 640x480)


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
        ok, why = self._verify_set_down(a, table, slot_xy)
        self._undock()
        if not ok:  # (where it let go stays its best guess of where the object stands: an obstacle)
            return False, why
        a.believed_delivered = True
        return True, ""

    def _check_views(self, table, slot_xy, obj):
        """Head poses for the check of a set-down: at the slot, then the same from another
        head pose (tilted further down and panned a little: what fell off toward the robot,
        or stands behind a neighbour from the first pose), then a search of the whole table."""
        top = table.size[2]
        pan, tilt = self.robot.head_angles_for((slot_xy[0], slot_xy[1], top + obj.size[2] / 2))
        views = [("slot", pan, tilt, "vga"), ("slot", pan + CHECK_PAN, tilt + CHECK_TILT, "vga")]
        pan0, tilt0 = self.robot.head_angles_for((table.center[0], table.center[1], top))
        views += [("table", pan0 + dp, tilt0, SEARCH_MODE) for dp in SEARCH_PANS]
        return views

    def _verify_set_down(self, a: ObjectReport, table, slot_xy) -> tuple[bool, str]:
        """Look at what was just set down.  Raise Retry (with recovery) when the camera sees it
        lying or off its slot.  "Not seen" is never "placed": it looks again from another head
        pose, then over the whole table; (False, why) when it is nowhere to be seen (lost), when
        what stands at the slot looks like something else (a swap it cannot resolve), or when
        it was seen bad and there is no recovery.  (True, "") when seen upright at its slot."""
        from breakfast_cli.robot.views import FUSE_RADIUS, competes

        obj = self.catalog.get(a.item)
        top = table.size[2]
        st = Step("look", object=a.item, table=table.name)
        other_at_slot = None
        n = 0
        for where, pan, tilt, mode in self._check_views(table, slot_xy, obj):
            self._check_budget(a)
            self.robot.point_head(pan, tilt)
            frame, dets = self._take_view(st, a, 98, mode=mode)
            n += 1
            placed = [d for d in dets if d.position is not None and competes(d, obj)]
            at_slot = [d for d in placed if math.dist(d.position[:2], slot_xy) < FUSE_RADIUS + SLOT_TOL]
            mine = [d for d in placed if d.label == a.item]
            rival = max((d for d in at_slot if d.label != a.item), key=lambda d: d.score, default=None)
            if not mine:
                if rival is not None:
                    other_at_slot = rival
                self._say(f"check: the {a.item} is not in view {'at its slot' if where == 'slot' else 'on the table'}"
                          f" (view {n}); looking again")
                continue
            d = min(mine, key=lambda d: math.dist(d.position[:2], slot_xy))  # the one it set down
            off = math.dist(d.position[:2], slot_xy)
            lying = obj.shape != "sphere" and abs(d.position[2] - (top + obj.size[2] / 2)) > UPRIGHT_Z_TOL
            self._say(f"check: {a.item} seen {off * 100:.1f} cm from its slot" + (", lying" if lying else ""))
            verdict = set_down_verdict(off, lying)
            doubt = verdict == "doubt"
            if verdict != "laid":
                why = (f"the {a.item} is {'lying' if lying else 'off its slot'} ({off * 100:.1f} cm away)" if not doubt
                       else f"the {a.item} may be off its slot ({off * 100:.1f} cm away, within its check's error "
                            f"of the {SLOT_TOL * 100:.0f} cm limit)")
                if self.recovery:
                    raise Retry("bad set-down", why)
                return False, f"set down badly: {why}"
            return True, ""
        if other_at_slot is not None:
            what = UNKNOWN_LOOKALIKE if other_at_slot.label == UNKNOWN else other_at_slot.label
            a.believed_mistaken_for = what
            return False, (f"what it set down at slot looks like {'an ' + what if what == UNKNOWN_LOOKALIKE else 'the ' + what}"
                           f", not the {a.item} ({n} views): not believed laid")
        return False, (f"lost after the set-down: the {a.item} was seen neither at its slot nor elsewhere on the "
                       f"{table.name} table in {n} views")


def set_down_verdict(off: float, lying: bool) -> str:
    """What the check of a set-down makes of the object seen `off` metres from its slot:
    "laid"; "bad" (lying, or beyond SLOT_TOL); or "doubt" (within CHECK_ERROR of the limit:
    it cannot tell it is at its slot)."""
    if lying or off > SLOT_TOL:
        return "bad"
    return "doubt" if off > SLOT_TOL - CHECK_ERROR else "laid"
