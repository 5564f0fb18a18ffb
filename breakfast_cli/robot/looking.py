"""The executor's looking: scan a table with the head, look again from other base poses
(next-best views, robot/views.py), fuse what every view detected, and take the close look
before a grasp.

A mixin of robot.executor.Executor (its state: robot, localiser, detect, catalog, omap, ps,
costs, last_view, captures).
"""

from __future__ import annotations

import copy
import math
import time

import numpy as np

from breakfast_cli.planning.planner import Step
from breakfast_cli.perception.detection import UNKNOWN
from breakfast_cli.robot.attempt import UNKNOWN_LOOKALIKE, LookView, ObjectReport, bound_radius

MAX_LOOKS = 6
MAX_BASE_VIEWS = 2  # other base poses along the table a look may drive to (next-best views)
BASE_VIEW_PANS = (0.0, -0.3, 0.3)  # head poses at each of them
REFINE_RADIUS = 0.10  # a second, closer look's detection is the same object within this
CLOSE_MARGIN = 0.0  # a look-alike beats the wanted label at the close look when it scores this much higher
LOOK_PANS = (0.0, -0.38, 0.38)  # head pan about the table centre first ...
LOOK_TILTS = (0.2, -0.2)  # ... then up and down (the paper's robot nodded until it saw it)
# The views that scan a table for the object are taken in the camera's 320x240 mode (a
# quarter of the pixels to render and read: enough to find it and to dock in front of it);
# the close look before a grasp and the check of a set-down are taken at 640x480.
SCAN_MODE = "qvga"
REFUSE_NOD = 0.08  # rad: the close look's second head pose when what it saw conflicts with the scan


class Looking:
    def look(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """Look for a.item on st.table (at the dining table: docked at its slot, to check it)."""
        if st.table == self.scene.dining.name and self._stage is None and a.slot is not None:
            ok, why = self._dock_at(self.scene.dining, self.scene.dining.to_world(self.scene.dining.slots[a.slot]))
            if not ok:
                return False, why
        self._measure_table(st.table)  # the table's height and edge from its own depth (Executor)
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
        r = bound_radius(obj)
        explained = [(d.position, r, obj.size[2]) for d in dets if d.label == a.item and d.position is not None]
        self.omap.integrate(frame, explained)
        self.costs["map_cpu_s"] += time.thread_time() - t0
        # one way, a plain copy: a recording's /obstacle_map (what the arm plans around)
        self.hw.publish("obstacle_map", {"points": self.omap.occupied_points().astype(np.float32)})

    def object_map(self, table: str):
        """The robot's object map of a table (robot/views.FusedDetections): every view of it
        this setup, fused; kept across looks and attempts."""
        from breakfast_cli.robot.views import FusedDetections

        if table not in self.object_maps:
            self.object_maps[table] = FusedDetections()
        return self.object_maps[table]

    def _take_view(self, st: Step, a: ObjectReport, k: int, mode: str = SCAN_MODE):
        """One frame and its detections: seen objects become proxies, the depth goes into the
        obstacle map, the detections into the table's object map (as view self.view_id, a
        number of the whole setup; `k` names the view within its look)."""
        frame = self._frame(mode)
        dets = self._detect(frame)
        a.views += 1
        self.view_id += 1
        self.last_view = LookView(st.table, frame, list(dets))
        self._lookviews[self.view_id] = self.last_view
        if self.captures:
            self._capture_look(frame, dets, a.item, k)
        self._seen(frame, dets, a)
        self._map_frame(frame, dets, a)
        self.object_map(st.table).add([d for d in dets if _mappable(d)], self.view_id, frame)
        return frame, dets

    def forget_place(self, table: str, xyz) -> None:
        """What stood at xyz on the table is gone or disturbed (picked up, pushed by an empty
        grasp): its object map forgets that place."""
        if xyz is not None and table in self.object_maps:
            self.object_maps[table].forget_near(xyz)

    def _look(self, st: Step, a: ObjectReport) -> tuple[bool, str]:
        """Scan the table with the head; when the object is not found, or a look-alike competes
        with it at the same place, look again from other base poses (next-best views), fusing
        what every view detected.  Bounded: MAX_LOOKS head poses here, MAX_BASE_VIEWS places
        of BASE_VIEW_PANS head poses each, and the object's time budget."""
        from breakfast_cli.robot.views import DECIDE_MARGIN, FusedDetections, competes, lookalikes  # noqa: F401

        obj = self.catalog.get(a.item)

        table = self.scene.tables[st.table]
        top = table.size[2]
        centre = (table.center[0], table.center[1], top)
        if st.table == self.scene.dining.name and a.slot is not None:
            centre = (*table.to_world(table.slots[a.slot]), top)
        pan0, tilt0 = self.robot.head_angles_for(centre)
        views = [(pan0 + dp, tilt0) for dp in LOOK_PANS] + [(pan0, tilt0 + dt) for dt in LOOK_TILTS]
        views += [(pan0 + dp, tilt0 + dt) for dt in LOOK_TILTS for dp in LOOK_PANS[1:]]
        if table.role == "kitchen":
            # the back row, over what stands in front of it: the head tilted less, at the far
            # quarter of the table (in place of the plain nod up, within the same budget)
            back = self._back_row_point(table)
            if back is not None:
                views[4] = self.robot.head_angles_for(back)
        # the table's object map, as earlier looks left it: counting what may be the object or
        # compete with it
        fused = self.object_map(st.table)
        fused.focus(lambda d: competes(d, obj))
        frames = fused.frames
        rivals = lookalikes(self.catalog, a.item)
        rejected = getattr(a, "_rejected", [])
        n = 0

        def decided():
            # identity with a margin over every competing label at its place, catalog or not
            track, margin = fused.decide(a.item, rivals, exclude=rejected)
            return track, margin, track is not None and margin >= DECIDE_MARGIN

        self._lookviews = {}
        for pan, tilt in views[:MAX_LOOKS]:
            self._check_budget(a)
            self.robot.point_head(pan, tilt)
            self._take_view(st, a, n)
            n += 1
            if decided()[2]:
                return self._chose(st, a, fused, frames, top, n, rivals)
            self._say(f"look: no {a.item} in view {n} (head {pan:+.2f}, {tilt:+.2f})"
                      if not fused.candidates(a.item) else
                      f"look: the {a.item} and {self._rival_words(fused, a.item, rivals, rejected)} compete (view {n})")
        places = 1
        if self._stage is None and table.role == "kitchen":
            n += self._look_from_elsewhere(st, a, table, fused, decided, n)
            places += len(self._places_looked)
            if decided()[2]:
                return self._chose(st, a, fused, frames, top, n, rivals)
        track, margin, _ = decided()
        if track is not None and margin > 0:
            self._say(f"look: the {a.item} is likelier than {self._rival_words(fused, a.item, rivals, rejected)} "
                      f"(margin {margin:.2f}); taking it to a closer look")
            return self._chose(st, a, fused, frames, top, n, rivals)
        if track is not None:
            rival = self._rival_words(fused, a.item, rivals, rejected)
            a.believed_mistaken_for = UNKNOWN_LOOKALIKE if rival.startswith("an unknown") else \
                FusedDetections.competitor(track, a.item)
            return False, (f"the {a.item} could not be told from {rival} in {n} views from {places} "
                           f"place{'s' if places > 1 else ''}")
        return False, f"the {a.item} was not detected in {n} views" + (f" from {places} places" if places > 1 else "")

    def _rival_words(self, fused, item: str, rivals, rejected) -> str:
        """What competes with the object at its likeliest place, in words."""
        from breakfast_cli.robot.views import FusedDetections

        track, _ = fused.decide(item, rivals, exclude=rejected)
        other = FusedDetections.competitor(track, item) if track is not None else None
        if other is None:
            return "its look-alike"
        return "an unknown look-alike" if other == UNKNOWN else f"the {other}"

    def _back_row_point(self, table):
        """The middle of the table's far quarter as seen from the approach side (in the map)."""
        ax, ay, yaw = table.approach
        far = 0.25 * (table.size[0] if abs(math.cos(yaw - table.yaw)) > 0.7 else table.size[1])
        return (table.center[0] + math.cos(yaw) * far, table.center[1] + math.sin(yaw) * far, table.size[2])

    def _look_from_elsewhere(self, st, a, table, fused, decided, n) -> int:
        """Drive to the next-best base poses along the table and look from each; returns how
        many views it took (the places it looked from in self._places_looked)."""
        from breakfast_cli.robot.views import base_view_candidates, next_best_view

        self._places_looked = []
        taken = 0
        visited = [self.robot.base_pose()]
        cands = base_view_candidates(table, self.nav)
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
            self._places_looked.append(pose)
            other_side = abs(math.remainder(pose[2] - table.approach[2], 2 * math.pi)) > 0.5
            ahead = (pose[0] + math.cos(pose[2]) * 0.95, pose[1] + math.sin(pose[2]) * 0.95, top)
            pan0, tilt0 = self.robot.head_angles_for(ahead)
            self._say(f"look: from {'another side of' if other_side else 'elsewhere along'} {st.table} "
                      f"({pose[0]:.2f}, {pose[1]:.2f})")
            for dp in BASE_VIEW_PANS:
                self._check_budget(a)
                self.robot.point_head(pan0 + dp, tilt0)
                self._take_view(st, a, n + taken)
                taken += 1
                if other_side:
                    self._side_views[self.view_id] = pose
                if decided()[2]:
                    break
            self.costs["base_view_sim_s"] += self.robot.sim_time - s0
            if decided()[2]:
                break
        return taken

    def _chose(self, st, a, fused, frames, top, n, rivals) -> tuple[bool, str]:
        track, margin = fused.decide(a.item, rivals, exclude=getattr(a, "_rejected", []))
        view, seen = track.last_by_label[a.item]
        # seen from another side of the table only: the pick docks on that side first
        a._side = self._side_views.get(view) if all(v in self._side_views for v in track.views) else None
        d = copy.copy(seen)
        d.position = tuple(float(v) for v in track.fused_position)  # the fused position
        # the view it came from is the look's last view, with the fused detection in it (an
        # agent driving breakfast_cli.env picks from there)
        lv = self._lookviews.get(view, self.last_view)
        if not any(x is seen for x in lv.detections):
            # seen last in an earlier look's view: it stands in for this view's own detection
            # of it there (or joins the view's detections)
            from breakfast_cli.robot.views import FUSE_RADIUS

            here = [x for x in lv.detections if x.label == seen.label and x.position is not None
                    and math.dist(x.position[:2], d.position[:2]) < FUSE_RADIUS]
            seen = min(here, key=lambda x: math.dist(x.position[:2], d.position[:2])) if here else None
            if seen is None:
                lv.detections = lv.detections + [d]
        lv.detections = [d if x is seen else x for x in lv.detections]
        lv.chosen = d
        self.last_view = lv
        self.use_detection(a, frames.get(view, self.last_view.frame), d, top)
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


    def _look_closer(self, a: ObjectReport, table) -> str:
        """Docked, look again at the object from close by at 640x480 and keep the best-scoring
        detection of it in the frame (not the nearest to the first estimate).  Returns "ok";
        "moved" when that detection stands elsewhere than the arm was docked for (dock again);
        or "rejected" when something else (a look-alike, catalog or not: "unknown") outscores
        it at the place it was thought to be, and it is seen nowhere else (that place is then
        passed over, and it looks again)."""
        from breakfast_cli.robot.views import FUSE_RADIUS, competes

        obj = self.catalog.get(a.item)
        self.robot.look_at(a.perceived)
        st = Step("look", object=a.item, table=table.name)
        frame, dets = self._take_view(st, a, 99, mode="vga")
        rejected = getattr(a, "_rejected", [])
        placed = [d for d in dets if d.position is not None and competes(d, obj)]

        def contest(at):
            """(best detection of the object, best competitor) within FUSE_RADIUS of `at`."""
            here = [d for d in placed if math.dist(d.position[:2], at[:2]) < FUSE_RADIUS]
            mine = [d for d in here if d.label == a.item]
            other = [d for d in here if d.label != a.item]
            return (max(mine, key=lambda d: d.score) if mine else None,
                    max(other, key=lambda d: d.score) if other else None)

        def holds(at) -> bool:
            me, other = contest(at)
            return me is not None and (other is None or other.score - me.score <= CLOSE_MARGIN)

        mine = sorted((d for d in placed if d.label == a.item
                       and not any(math.dist(d.position[:2], x[:2]) < FUSE_RADIUS for x in rejected)),
                      key=lambda d: -d.score)
        best = next((d for d in mine if holds(d.position)), None)
        if best is None:
            me, other = contest(a.perceived)
            if other is not None and self._refused_says_other(a, table, dets, obj):
                what = "an unknown look-alike" if other.label == UNKNOWN else f"the {other.label}"
                self._say(f"look closer: that is {what}, not the {a.item} (score {other.score:.2f}); looking again")
                a._rejected = rejected + [a.perceived]
                a.believed_mistaken_for = UNKNOWN_LOOKALIKE if other.label == UNKNOWN else other.label
                self.lookalike_catches += 1
                return "rejected"
            self._seen_close = False
            self._say(f"look closer: {a.item} not seen again; keeping the first estimate")
            return "ok"
        self._seen_close = True
        a.believed_mistaken_for = None  # the object itself, seen: no longer a mistake it fears
        moved = math.dist(best.position[:2], a.perceived[:2]) > REFINE_RADIUS
        was = a.perceived
        self.use_detection(a, frame, best, table.size[2])
        if moved:
            me0, other0 = contest(was)
            there = ""
            if other0 is not None and (me0 is None or other0.score - me0.score > CLOSE_MARGIN):
                a._rejected = rejected + [was]  # never that place again
                self.lookalike_catches += 1
                there = (f"; {'an unknown look-alike' if other0.label == UNKNOWN else 'the ' + other0.label} "
                         f"stands where it was thought")
            self._say(f"look closer: the {a.item} is at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}) "
                      f"(score {best.score:.2f}), not where it was thought{there}; docking there")
            return "moved"
        self._say(f"look closer: {a.item} at ({a.perceived[0]:.3f}, {a.perceived[1]:.3f}, {a.perceived[2]:.3f})")
        return "ok"

    def _refused_says_other(self, a: ObjectReport, table, dets, obj) -> bool:
        """The close look saw something else where the object was thought to be: re-fuse its
        detections with what the look's views saw at that place, and believe the something
        else only when it wins there by the decision margin.  A conflict takes one more view
        (the head nodded a little); still without a margin either way, the object's own
        estimate is kept and the grasp goes ahead: the check of the set-down looks again at
        what it laid, and does not believe it laid what it cannot tell."""
        from breakfast_cli.robot.views import DECIDE_MARGIN, FUSE_RADIUS, competes

        fused = self.object_maps.get(table.name)
        if fused is None or len(fused.tracks) == 0:
            return True  # nothing seen before to weigh it against
        fused.focus(lambda d: competes(d, obj))

        def margin():
            near = [t for t in fused.tracks if math.dist(t.position[:2], a.perceived[:2]) < FUSE_RADIUS]
            if not near:
                return -1.0
            t = min(near, key=lambda t: math.dist(t.position[:2], a.perceived[:2]))
            return t.share(a.item) - max([t.share(k) for k in t.votes if k != a.item] + [0.0])

        m = margin()  # the close look's view is in the map already (_take_view)
        if abs(m) < DECIDE_MARGIN:
            pan, tilt = self.robot.head_angles_for(a.perceived)
            self.robot.point_head(pan, tilt + REFUSE_NOD)
            self._take_view(Step("look", object=a.item, table=table.name), a, 100, mode="vga")
            m = margin()
            self._say(f"look closer: the {a.item} and something else compete at its place; "
                      f"one more view (margin {m:+.2f})")
        return m <= -DECIDE_MARGIN

    def _capture_look(self, frame, dets, item, k) -> None:
        import cv2

        from breakfast_cli.perception.observe import annotate

        self.captures.mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(self.captures / f"look-{len(self.log):03d}-{item}-{k + 1}.png"), annotate(frame.rgb, dets))


def _mappable(d) -> bool:
    """A detection the object map keeps: placed, and not an "unknown" seen only in part (the
    detector could not tell what it is: no evidence either way)."""
    return d.position is not None and not getattr(d, "partial", False)
