"""The executor's picking: dock in front of (or beside) the perceived object, take the close
look, grasp from above where its obstacle map leaves room (robot/clearance.py), lift.

A mixin of robot.executor.Executor.
"""

from __future__ import annotations

import math

from breakfast_cli.planning.planner import Step
from breakfast_cli.robot.attempt import UNKNOWN_LOOKALIKE, ObjectReport, PickTry, Retry, bound_radius

NEIGHBOUR_RADIUS = 0.2  # m: seen objects this near the picked one are looked at again after the lift
NEIGHBOUR_MOVED = 0.03  # m a neighbour's detection may differ from before (about 2 sigma of a far look)
NEIGHBOUR_FELL = 0.03  # m its centre may have sunk: more is a box fallen on its side
NO_BASE_PATH = "no collision-free base path"  # the navigator's words when a pose cannot be reached
PICK_SHIFT = 0.22  # m along the table edge the base docks beside the object when it is hidden or the way in blocked


class Picking:
    # -- pick ------------------------------------------------------------------------------
    def _dock_at(self, table, target_xy, approach=None) -> tuple[bool, str]:
        work, stage = self.nav.work_pose(table, target_xy, approach=approach)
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
        shifts = [(sh, None) for sh in self._pick_shifts(a, table, obj)]
        side = getattr(a, "_side", None)
        if side is not None:  # seen from another side of the table: dock there first
            shifts = [(0.0, side)] + shifts[:2]
        near = lambda xyz: math.dist(xyz[:2], a.perceived[:2]) < NEIGHBOUR_RADIUS  # noqa: E731
        k, back = 0, False
        while k < len(shifts):
            shift, approach = shifts[k]
            last = k + 1 == len(shifts)
            if res is not None and not _map_blocked(res.reason):
                break
            if k:
                self._undock()
            k += 1
            ok, why = self._dock_and_look(st, a, table, shift, approach)
            if not ok:
                if k == 1 or not why.startswith(NO_BASE_PATH):
                    return False, why
                # beside it, where the base does not fit (a wall, another table): the next
                # pose, or at the end back to the first, to grasp on the look's estimate
                self._say(f"pick {a.item}: cannot dock {shift:+.2f} m beside it ({why}); trying another base pose")
                self._stage = None
                if last and res is None and not back:
                    shifts.append(shifts[0])
                    back = True
                continue
            tried.append(shift)
            if not self._seen_close and not last:
                self._say(f"the {a.item} is hidden from here; docking beside it instead")
                continue
            attempt = PickTry(frame=a.frame, perceived=a.perceived)
            a.tries.append(attempt)
            # its own voxels must not block its fingers (what stands beside it stays in the map)
            self.omap.clear_object(a.perceived, bound_radius(obj), obj.size[2])
            before = {lab: p.pos for lab, p in self.ps.proxies.items() if lab != a.item and near(p.pos)}
            res = pick(self.robot, self.ps, obj, a.perceived, a.perceived_yaw, table.size[2], self.rng, label=a.item,
                       on_closed=lambda: self._stamp_closed(a, attempt), omap=self.omap, arm=self.arm)
            if res.grasp is not None:
                a.grasp_axis, a.grasp_approach = grasp_axis(res.grasp), "top"
            self._say(f"pick {a.item}: {'ok' if res.ok else res.reason}"
                      + (f" (opened {res.grasp.opening * 100:.1f} cm, fingers {res.width * 100:.1f} cm apart, "
                         f"{a.grasp_axis} grasp)" if res.ok and res.grasp.opening is not None else "")
                      + (f" (fingers {res.width * 100:.1f} cm apart, {a.grasp_axis} grasp)"
                         if res.ok and res.grasp.opening is None else ""))
            if res.ok or not _map_blocked(res.reason):
                break
        if res is None:
            return False, f"the {a.item} was hidden from {len(tried)} base poses"
        if not res.ok:
            if res.reason.startswith("grasp not verified"):
                self.forget_place(st.table, a.perceived)  # what the fingers met there may have moved
                raise Retry("empty pick", f"pick came up empty ({res.reason})", st.table)
            if _map_blocked(res.reason) and len(tried) > 1:
                last = res.reason.split(f"no collision-free grasp of the {a.item}")[-1].strip(" :()")
                return False, (f"no collision-free grasp of the {a.item} from {len(tried)} base poses"
                               + (f" (last: {last})" if last else ""))
            return False, res.reason
        a.grasp = res.grasp
        self._check_neighbours(a, table, before)
        self.forget_place(st.table, a.tries[-1].perceived)  # it is in the hand now
        self._undock()
        return True, ""

    def _check_neighbours(self, a: ObjectReport, table, before: dict) -> None:
        """After the lift, one look at the neighbours the robot had seen beside the object
        (its collision proxies within NEIGHBOUR_RADIUS): a note when one moved or fell."""
        if not before:
            return
        self.robot.look_at(a.tries[-1].perceived if a.tries else a.perceived)
        frame, dets = self._take_view(Step("look", object=a.item, table=table.name), a, 97, mode="vga")
        for label, xyz in sorted(before.items()):
            seen = [d for d in dets if d.label == label and d.position is not None]
            if not seen:
                continue  # hidden by the arm or out of view: no news either way
            d = min(seen, key=lambda d: math.dist(d.position[:2], xyz[:2]))
            moved = math.dist(d.position[:2], xyz[:2])
            fell = xyz[2] - d.position[2] > NEIGHBOUR_FELL
            if moved > NEIGHBOUR_MOVED or fell:
                note = (f"lifting the {a.item} {'knocked over' if fell else 'moved'} the {label} "
                        f"({moved * 100:.1f} cm)")
                a.noticed.append(note)
                self._say(f"check: {note}")
                self.forget_place(table.name, xyz)  # where it stood before: its map starts again there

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

    def _dock_and_look(self, st: Step, a: ObjectReport, table, shift: float, approach=None) -> tuple[bool, str]:
        """Dock in front of the perceived object (`shift` metres to one side of it along the
        table edge, so the arm reaches round what stands in front of it) and take the close
        look; something else caught there sends it back to look again, the object seen
        better elsewhere in the frame docks it there (three docks at most)."""
        for _ in range(3):
            if self._stage is None:
                ax, ay, yaw = table.approach if approach is None else approach
                target = (a.perceived[0] - math.sin(yaw) * shift, a.perceived[1] + math.cos(yaw) * shift)
                ok, why = self._dock_at(table, target, approach)
                if not ok:
                    return False, why
            seen = self._look_closer(a, table)
            if seen == "ok":
                return True, ""
            self._undock()
            if seen == "moved":
                continue
            ok, why = self._look(Step("look", object=a.item, table=st.table), a)
            if not ok:
                return False, why
        what = "an unknown look-alike" if a.believed_mistaken_for == UNKNOWN_LOOKALIKE else "its look-alike"
        return False, f"the {a.item} could not be told from {what} before the grasp"

    def _stamp_closed(self, a: ObjectReport, attempt: PickTry) -> None:
        attempt.closed_tag = f"closed:{a.item}:{len(a.tries)}"
        self.hw.stamp(attempt.closed_tag)



def _map_blocked(reason: str) -> bool:
    """A pick that failed before moving because the way in was not free (worth another base pose)."""
    return reason.startswith(("no collision-free", "no arm path", "no straight descent"))
