"""A robot that knows what it does not know (issue 32): open-set perception, identity by
evidence, views from another side, openings sized to the object, and an honest self-report.

Scenes are small and built for the test (breakfast_cli.world.layouts); detectors that hide or
relabel what the real one sees stand in for what a camera can miss, so that each case is the
one named, whatever the seed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.scene import load_scene
from breakfast_cli.world.layouts import TABLES, fixed_layout, lookalike_layout, write_layout

CATALOG = load_catalog()


def _run(tmp_path, objects, distractors, items, seed=0, detect=None, tables=None):
    from breakfast_cli.sessions.episode import run_setup

    path = write_layout(fixed_layout(objects, distractors, tables), tmp_path / f"scene-{seed}.yaml")
    scene = load_scene(path, CATALOG)
    return run_setup(items, seed=seed, catalog=CATALOG, scene=scene, detect=detect)


def _open_detector():
    """The shipped detector with its open set on (it reports 'unknown')."""
    from breakfast_cli.perception.detection import enable_open_set
    from breakfast_cli.perception.detector import load_detector

    detect, ok = enable_open_set(load_detector(None, CATALOG).detect)
    assert ok
    return detect


def _at_dining(pose) -> bool:
    return pose.t[0] < 0.0  # the dining table is at x = -2.5, the kitchen tables at x = 3


# -- fast: the pieces ---------------------------------------------------------------------------
def test_lookalike_appearances_of_training_and_test_share_no_hue_band_or_pattern():
    import colorsys

    from breakfast_cli.house.lookalikes import HELD_OUT_PATTERNS, HUE_BANDS, TRAIN_PATTERNS, lookalike_design

    assert not set(TRAIN_PATTERNS) & set(HELD_OUT_PATTERNS)
    rng = np.random.default_rng(0)
    for held_out in (False, True):
        for k in range(40):
            d = lookalike_design(rng, CATALOG.get("milk"), f"oat_{k}", held_out)
            assert d.name not in CATALOG and d.shape == "box"
            assert all(abs(a - b) <= 0.1 * b + 1e-9 for a, b in zip(d.size, CATALOG.get("milk").size))
            assert d.label.pattern in (HELD_OUT_PATTERNS if held_out else TRAIN_PATTERNS)
            for rgb in (d.label.colour, d.label.ink):  # the print (a brand keeps the body's colour)
                h, s, v = colorsys.rgb_to_hsv(*rgb)
                if s > 0.2:  # a coloured (not neutral) print: its hue band tells the halves apart
                    assert int(h * HUE_BANDS) % 2 == (1 if held_out else 0)


def test_the_lookalike_layout_puts_lookalikes_beside_their_objects_and_some_at_the_back(tmp_path):
    items = ("milk", "cup", "cereal", "honey", "apple")
    backs = 0
    for seed in range(4):
        doc = lookalike_layout(seed, CATALOG, items)
        assert doc == lookalike_layout(seed, CATALOG, items)
        scene = load_scene(write_layout(doc, tmp_path / f"l{seed}.yaml"), CATALOG)  # loads: nothing overlaps
        kinds = {d.name.rsplit("_", 1)[0]: d for d in scene.distractors.values()}
        assert {"oat_drink", "mug", "muesli", "spread_jar"} <= set(kinds)
        milk, oat = scene.objects["milk"], kinds["oat_drink"]
        assert oat.table == milk.table and math.dist(oat.at, milk.at) < 0.16
        assert oat.shape == "box" and abs(oat.size[2] - 0.2) <= 0.021
        sx = TABLES[0]["size"][0] / 2
        backs += sum(1 for p in scene.objects.values() if p.at[0] > sx / 3)
    assert backs > 0


def test_identity_needs_a_margin_over_any_competing_label_unknown_included():
    from types import SimpleNamespace

    from breakfast_cli.robot.views import DECIDE_MARGIN, FusedDetections

    det = lambda label, score, x: SimpleNamespace(label=label, score=score, box=(0, 0, 1, 1), position=(x, 0.0, 0.85))  # noqa: E731
    fused = FusedDetections()
    fused.add([det("milk", 0.56, 2.80)], 0)
    fused.add([det("unknown", 0.6, 2.80)], 1)
    track, margin = fused.decide("milk")
    assert margin < DECIDE_MARGIN and FusedDetections.competitor(track, "milk") == "unknown"
    fused.add([det("milk", 0.9, 2.95)], 2)  # the real milk, elsewhere, uncontested
    track, margin = fused.decide("milk")
    assert abs(track.position[0] - 2.95) < 1e-6 and margin == 1.0


def test_the_detector_answers_unknown_only_when_asked_and_checks_width():
    from breakfast_cli.perception.detection import UNKNOWN, enable_open_set
    from breakfast_cli.perception.detector import load_detector

    det = load_detector(None, CATALOG)
    detect, ok = enable_open_set(det.detect)
    assert ok and det.report_unknown is False  # the detector itself left alone (a cache shares it)
    plain = lambda *a: []  # noqa: E731
    assert enable_open_set(plain) == (plain, False)  # a plain callable cannot
    assert UNKNOWN not in CATALOG
    # a frame of the tidy household: the open-set answers are the closed ones plus unknowns
    from breakfast_cli.world.world import open_world
    from breakfast_cli.synthetic.dataset import household_capture

    pytest.importorskip("pybullet")
    scene = load_scene(None, CATALOG)
    with open_world(scene, CATALOG, seed=0, settle=0) as world:
        f = household_capture(world, 3, labels=False).frame
    closed = det.detect(f.rgb, f.depth, f.intrinsics, f.pose)
    opened = detect(f.rgb, f.depth, f.intrinsics, f.pose)
    assert UNKNOWN not in {d.label for d in closed}
    assert [d.as_dict() for d in opened if d.label != UNKNOWN] == [d.as_dict() for d in closed]

    class Seg:  # a 7 cm square top, and a 20 cm wide one
        def __init__(self, w):
            g = np.linspace(-w / 2, w / 2, 12)
            xx, yy = np.meshgrid(g, g)
            self.pts = np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, 0.95)], 1)
            self.heights = np.full(xx.size, 0.2)

    assert det.width_fits("milk", Seg(0.07)) and not det.width_fits("milk", Seg(0.20))


def test_pregrasp_opening_is_sized_to_the_object_within_the_stroke_and_the_sweep_uses_it():
    from breakfast_cli.body.spec import GRIPPER_MAX
    from breakfast_cli.robot.clearance import OPENING_MARGIN, grasp_candidates, grasp_obstruction
    from breakfast_cli.robot.occupancy import ObstacleMap

    honey = CATALOG.get("honey")
    cands = grasp_candidates(honey, (3.0, -1.8, 0.81), None, 0.75, 0.0)
    sized = [c for c in cands if c.opening < 2 * GRIPPER_MAX]
    assert sized and all(abs(c.opening - (0.06 + 2 * OPENING_MARGIN)) < 1e-9 for c in sized)
    assert all(c.opening <= 2 * GRIPPER_MAX for c in cands)
    assert cands[0].opening == 2 * GRIPPER_MAX  # fully open first: the most slack where there is room
    assert len(sized) == len(cands) // 2  # every closing direction both ways
    # a box of unknown yaw: its width across the fingers is unknown, fully open
    assert all(c.opening == 2 * GRIPPER_MAX for c in grasp_candidates(CATALOG.get("milk"), (3.0, -1.8, 0.85),
                                                                       None, 0.75, 0.0))
    # obstacles where fully open fingers come down, clear of the sized ones
    scene = load_scene(None, CATALOG)
    omap = ObstacleMap(scene)
    g = sized[0]
    phi = g.psi + math.pi / 2
    grid = omap.grids["kitchen-1"]
    for side in (1, -1):
        r = GRIPPER_MAX + 0.006  # where a fully open finger's centre comes down
        x, y = g.grasp[0] + side * r * math.cos(phi), g.grasp[1] + side * r * math.sin(phi)
        i = int((x - grid.origin[0]) / 0.01)
        j = int((y - grid.origin[1]) / 0.01)
        grid.logodds[i, j, :10] = 5.0  # a bottle's lower 10 cm: below the palm, where the fingers go
        grid.seen[i, j] = True
    wide = [c for c in cands if c.opening == 2 * GRIPPER_MAX and abs(c.psi - g.psi) < 1e-9][0]
    assert grasp_obstruction(omap, wide) > 0 and grasp_obstruction(omap, g) == 0


def test_silent_failures_count_what_it_believed_and_was_not():
    from breakfast_cli.command_line.sim_reports import silent_failures

    o = lambda delivered, silent, user=False: {"delivered": delivered, "silent": silent, "user_fetch": user}  # noqa: E731
    runs = [[{"objects": [o(True, False), o(False, True), o(False, False), o(True, False, True)]}],
            [{"objects": [o(False, True)]}]]
    assert silent_failures(runs) == {"silent": 2, "failed_objects": 3, "share": round(2 / 3, 4)}
    assert silent_failures([[{"objects": [o(True, False)]}]]) == {"silent": 0, "failed_objects": 0, "share": 0.0}


# -- whole setups ----------------------------------------------------------------------------
@pytest.mark.slow
def test_an_unknown_lookalike_beside_the_object_is_not_fetched(tmp_path):
    """An oat-drink carton of the milk's size beside the milk.  From afar (the scan's 320x240
    frames) the detector takes it for the milk, and surer than the milk itself; the close look
    at 640x480 sees a thing none of its objects: the robot passes it over, finds the milk and
    never closes its fingers on the carton."""
    pytest.importorskip("pybullet")
    from breakfast_cli.perception.detection import UNKNOWN

    base = _open_detector()
    oat_at = (3.0 - 0.2, -1.8 + 0.12)
    # where the carton is, as the robot places what it sees: its own map and biased laser put it a few
    # cm off the truth, and the milk stands 22 cm away, so 10 cm tells the two apart
    OAT_NEAR = 0.10

    def far_sighted(rgb, depth, intr, pose):
        dets = base(rgb, depth, intr, pose)
        if rgb.shape[1] <= 320:
            for d in dets:
                if d.position is not None and math.dist(d.position[:2], oat_at) < OAT_NEAR:
                    d.label, d.score = "milk", 1.0  # surer than any real detection
        else:
            for d in dets:  # the close look: what stands at the carton's place is no catalog object
                if d.position is not None and math.dist(d.position[:2], oat_at) < OAT_NEAR:
                    d.label = UNKNOWN
        return dets

    oat = {"name": "oat_drink", "table": "kitchen-1", "at": [-0.2, 0.12], "shape": "box",
           "size": [0.07, 0.07, 0.2], "colour": [0.93, 0.92, 0.88], "mass": 0.5,
           "label": {"colour": [0.55, 0.75, 0.25], "pattern": "stripes", "ink": [0.2, 0.3, 0.1],
                     "lid": [0.8, 0.8, 0.8]}}
    r = _run(tmp_path, {"milk": ("kitchen-1", (-0.2, -0.1), 0.0)}, [oat], ["milk"], detect=far_sighted)
    log = "\n".join(r.log)
    milk = r.to_json()["objects"][0]
    # it passes the carton over: told at the close look, whether it saw the milk beside it then or not
    assert ("that is an unknown look-alike, not the milk" in log
            or "an unknown look-alike stands where it was thought" in log), log
    assert milk["delivered"] and milk["believed_delivered"] and milk["mistaken_for"] is None, log
    assert r.to_json()["contacts"]["distractors"] == 0, log


@pytest.mark.slow
def test_a_hidden_object_is_found_from_another_side(tmp_path):
    """A kitchen table in the open, the honey behind a long, tall box as seen from its approach
    side and from along that side: the robot drives round to the table's back, sees it there,
    and fetches it."""
    pytest.importorskip("pybullet")
    tables = [{"name": "kitchen-1", "role": "kitchen", "center": [2.0, -1.2], "size": [0.6, 1.2, 0.75], "yaw": 0.0,
               "approach": [1.05, -1.2, 0.0]}, dict(TABLES[-1])]
    wall = {"name": "long_box", "table": "kitchen-1", "at": [-0.02, 0.0], "shape": "box", "size": [0.12, 1.0, 0.32],
            "colour": [0.5, 0.3, 0.2], "mass": 2.0}
    r = _run(tmp_path, {"honey": ("kitchen-1", (0.2, -0.1), 0.0)}, [wall], ["honey"], tables=tables)
    log = "\n".join(r.log)
    o = r.to_json()["objects"][0]
    assert "look: no honey in view 1" in log and "from another side of kitchen-1" in log, log
    assert o["perceived_error_m"] is not None and not o["pe"], log


@pytest.mark.slow
def test_a_set_down_out_of_view_is_looked_for_and_reported_lost(tmp_path):
    """After the set-down the camera never sees the milk on the dining table (a detector blind
    to it there): the robot looks again from another head pose, searches the table, and
    reports it lost instead of believing it laid."""
    pytest.importorskip("pybullet")
    base = _open_detector()

    def blind_at_dining(rgb, depth, intr, pose):
        dets = base(rgb, depth, intr, pose)
        return [d for d in dets if not (d.label == "milk" and _at_dining(pose))]

    r = _run(tmp_path, {"milk": ("kitchen-1", (-0.2, 0.0), 0.0)}, [], ["milk"], detect=blind_at_dining)
    log = "\n".join(r.log)
    milk = r.to_json()["objects"][0]
    assert "check: the milk is not in view at its slot (view 1); looking again" in log, log
    assert "check: the milk is not in view on the table" in log, log
    assert "lost after the set-down" in milk["note"], log
    assert not milk["believed_delivered"] and not milk["silent"], log


@pytest.mark.slow
def test_a_swap_it_cannot_resolve_is_reported_not_believed(tmp_path):
    """What it sets down reads, on the dining table, as none of its objects: the robot cannot
    tell that it holds the milk; its report says so and does not count it laid."""
    pytest.importorskip("pybullet")
    from breakfast_cli.perception.detection import UNKNOWN

    base = _open_detector()

    def doubtful_at_dining(rgb, depth, intr, pose):
        dets = base(rgb, depth, intr, pose)
        for d in dets:
            if d.label == "milk" and _at_dining(pose):
                d.label = UNKNOWN
        return dets

    r = _run(tmp_path, {"milk": ("kitchen-1", (-0.2, 0.0), 0.0)}, [], ["milk"], detect=doubtful_at_dining)
    milk = r.to_json()["objects"][0]
    assert milk["believed_mistaken_for"] == "unknown look-alike", r.log
    assert "looks like an unknown look-alike, not the milk" in milk["note"], r.log
    assert not milk["believed_delivered"] and not milk["silent"], r.log


def _pen(at, inner=0.06, wall=0.02, height=0.10):
    """Four low walls round `at` (table-local), `inner` from its centre to each wall's inner
    face: lower than the palm, so only the fingers' opening decides."""
    c, long_, short = inner + wall / 2, 2 * (inner + wall), 2 * (inner - 0.003)
    walls = [((0, c), (long_, wall)), ((0, -c), (long_, wall)), ((c, 0), (wall, short)), ((-c, 0), (wall, short))]
    return [{"name": f"wall{k}", "table": "kitchen-1", "at": [at[0] + dx, at[1] + dy], "shape": "box",
             "size": [sx, sy, height], "colour": [0.45, 0.3, 0.2], "mass": 3.0}
            for k, ((dx, dy), (sx, sy)) in enumerate(walls)]


def _sweep_edges(obj) -> tuple[float, float]:
    """How far from the object's centre the fingers' sweep reaches (clearance.grasp_obstruction:
    finger thickness and SWEEP_PAD past the inner face) with the opening sized to the object,
    and with the hand fully open."""
    from breakfast_cli.body.spec import GRIPPER_MAX
    from breakfast_cli.robot.clearance import FINGER_HALF, OPENING_MARGIN, SWEEP_PAD

    reach = 2 * FINGER_HALF[0] + SWEEP_PAD
    return min(obj.size[:2]) / 2 + OPENING_MARGIN + reach, GRIPPER_MAX + reach


def test_a_narrow_gap_is_grasped_with_a_narrower_opening():
    """The honey in a pen of low walls (into the fingers' reach, below the palm), midway
    between where the sized and the fully open fingers sweep: every fully open grasp is
    blocked, a sized one is free, and the pick's choice (grasping.free_grasps, the order
    it tries them in) is a sized one, opened to the honey's 6 cm plus the margin.

    Why not a whole setup: for the honey (the narrowest graspable object, 6 cm) in the
    Fetch's 11 cm stroke, the two sweeps' edges are only 1.5 cm apart (5.6 and 7.1 cm from
    its centre), so a pen midway leaves 0.75 cm either way, less than the map's 1 cm voxel
    plus the depth's noise at a wall's edge plus the estimate's error.  In the simulated
    setup that test used to run, which way it went turned on them: walls at 6.35 cm blocked
    the sized grasp on one seed, walls at 6.6 cm let the fully open one through on another.
    Here the map holds the walls where they stand, voxel-centred, and the estimate is exact."""
    from breakfast_cli.robot.clearance import OPENING_MARGIN, grasp_candidates
    from breakfast_cli.robot.grasping import free_grasps
    from breakfast_cli.robot.occupancy import RESOLUTION, ObstacleMap

    honey = CATALOG.get("honey")
    sized_edge, full_edge = _sweep_edges(honey)
    assert full_edge - sized_edge == pytest.approx(0.015)
    omap = ObstacleMap(load_scene(None, CATALOG))
    grid = omap.grids["kitchen-1"]
    # the honey at a voxel's centre on kitchen-1's top, the pen's walls one voxel thick
    ij0 = (np.array([3.0, -1.8]) - grid.origin[:2]) // RESOLUTION
    at = grid.origin[:2] + (ij0 + 0.5) * RESOLUTION
    ring = round((sized_edge + full_edge) / 2 / RESOLUTION)  # voxels from its centre to the walls'
    assert sized_edge < ring * RESOLUTION < full_edge
    for di in range(-ring, ring + 1):
        for dj in range(-ring, ring + 1):
            if max(abs(di), abs(dj)) == ring:
                i, j = int(ij0[0] + di), int(ij0[1] + dj)
                grid.logodds[i, j, :10] = 5.0  # walls 10 cm high: below the palm, into the fingers' reach
                grid.seen[i, j] = True
    cands = grasp_candidates(honey, (at[0], at[1], 0.75 + honey.size[2] / 2), None, 0.75, 0.0)
    free, blocked = free_grasps(omap, cands)
    full = [c for c in cands if c.opening == max(c.opening for c in cands)]
    assert blocked == len(full) and free, "every fully open grasp blocked, a sized one free"
    assert free[0].opening == pytest.approx(honey.size[0] + 2 * OPENING_MARGIN)
    # without the pen, the fully open grasps come first (the most slack for the estimate)
    free, blocked = free_grasps(ObstacleMap(load_scene(None, CATALOG)), cands)
    assert blocked == 0 and free[0].opening == max(c.opening for c in cands)


def test_the_object_map_lasts_across_looks_counts_what_competes_and_forgets_emptied_places():
    """One table's map (robot/views.FusedDetections) keeps every view's detections: a later
    look for another object starts from them; each look counts only what may be its object
    or compete with it (an unknown of another size does not); a place emptied by a pick is
    forgotten, with the frames only it used."""
    from types import SimpleNamespace

    from breakfast_cli.robot.views import DECIDE_MARGIN, FusedDetections, competes

    def det(label, score, x, y=0.0, **size):
        return SimpleNamespace(label=label, score=score, box=(0, 0, 1, 1), position=(x, y, 0.85), **size)

    fused = FusedDetections()
    # the look for the milk: the milk, an oat-drink carton of its size read "unknown", the cup
    fused.add([det("milk", 0.9, 2.80), det("unknown", 0.9, 2.90, top_height=0.2, top_width=0.08),
               det("cup", 0.8, 2.80, 0.3)], 1, frame="frame-1")
    milk, cup = CATALOG.get("milk"), CATALOG.get("cup")
    fused.focus(lambda d: competes(d, milk))
    assert fused.decide("milk")[1] >= DECIDE_MARGIN
    # later, the look for the cup: no new view needed to know where it is
    fused.focus(lambda d: competes(d, cup))
    track, margin = fused.decide("cup")
    assert margin >= DECIDE_MARGIN and abs(track.position[1] - 0.3) < 1e-9
    assert [t for t in fused.tracks if "unknown" in t.votes] == []  # a 20 cm carton is no cup's rival
    # a second view of the cup's place reads it as a mug-sized unknown: now it competes
    fused.add([det("unknown", 0.85, 2.80, 0.3, top_height=0.095, top_width=0.085)], 2, frame="frame-2")
    assert fused.decide("cup")[1] < DECIDE_MARGIN
    # the milk was picked up: its place is forgotten, and the frames only it used go too
    assert fused.forget_near((2.80, 0.0)) == 1
    fused.focus(lambda d: competes(d, milk))
    assert fused.decide("milk")[0] is None and "frame-1" in fused.frames.values()  # the cup still uses view 1
    fused.forget_near((2.80, 0.3))
    fused.forget_near((2.90, 0.0))
    assert fused.tracks == [] and fused.frames == {}


def test_an_unknown_seen_only_in_part_is_no_competitor():
    """A carton's top over a look-alike in front of it: the detector cannot tell what it is,
    which is no evidence that it is something else."""
    from types import SimpleNamespace

    from breakfast_cli.robot.views import competes

    milk = CATALOG.get("milk")
    whole = SimpleNamespace(label="unknown", score=0.6, position=(0, 0, 0), top_height=0.2, top_width=0.077,
                            base_height=0.01, partial=False)
    part = SimpleNamespace(**{**vars(whole), "base_height": 0.146, "partial": True})
    assert competes(whole, milk) and not competes(part, milk)


def test_held_out_appearances_of_catalog_objects_keep_the_object_and_change_its_dress():
    import colorsys

    from breakfast_cli.house.lookalikes import HELD_OUT_PATTERNS, HUE_BANDS, held_out_appearance

    rng = np.random.default_rng(0)
    for obj in CATALOG.objects:
        for kind in ("batch", "brand"):
            d = held_out_appearance(rng, obj, kind)
            assert (d.name, d.shape, d.size, d.mass, d.kind) == (obj.name, obj.shape, obj.size, obj.mass, obj.kind)
            assert (d.label is None) == (obj.label is None)
            if kind == "batch":
                assert all(abs(a - b) <= 0.08 + 1e-9 for a, b in zip(d.colour, obj.colour))
                if obj.label is not None:
                    assert (d.label.pattern, d.label.style) == (obj.label.pattern, obj.label.style)
            elif obj.label is not None:  # another brand: a held-out print on its own body and label style
                assert d.label.pattern in HELD_OUT_PATTERNS and d.label.style == obj.label.style
                h, s, _ = colorsys.rgb_to_hsv(*d.label.colour)
                assert s <= 0.2 or int(h * HUE_BANDS) % 2 == 1
    with pytest.raises(ValueError):
        held_out_appearance(rng, CATALOG.get("milk"), "vintage")


@pytest.mark.slow
def test_perception_eval_on_held_out_appearances_keeps_the_arrangements(run):
    """The same captures, the objects in another dress: the truth is the same, the report says
    which appearances it measured; a kind it does not know is refused with one line."""
    own = run.json("perception", "eval", "--images", "2", "--seed", "5")
    brand = run.json("perception", "eval", "--images", "2", "--seed", "5", "--appearances", "brand")
    assert own["appearances"] == "catalog" and brand["appearances"] == "brand"
    support = lambda r: {k: v["support"] for k, v in r["classes"].items() if v["support"]}  # noqa: E731
    assert support(own) == support(brand)
    assert "use batch or brand" in run("perception", "eval", "--appearances", "vintage", code=2).stderr
    assert "--appearances goes with" in run("perception", "eval", "--appearances", "brand", "--household",
                                            "cluttered", code=2).stderr


def test_a_piece_of_two_things_joined_by_depth_splits_in_two():
    """Two cartons a finger's width apart read as one piece 15 cm wide: too wide for a carton,
    it is split about its long axis into two carton-sized halves."""
    from breakfast_cli.perception.detector import top_width
    from breakfast_cli.perception.segment import Segment, split_in_two

    rng = np.random.default_rng(0)
    pts = []
    for cx in (0.0, 0.085):  # two 7 cm squares, 1.5 cm apart
        xy = rng.uniform(-0.035, 0.035, (400, 2)) + (cx, 0.0)
        pts.append(np.column_stack([xy, rng.uniform(0.0, 0.2, 400)]))
    pts = np.concatenate(pts)
    seg = Segment(np.arange(800), np.arange(800), pts, pts[:, 2], (0, 0, 800, 800))
    assert top_width(seg, whole=True) > 0.14
    halves = split_in_two(seg)
    assert halves is not None and all(top_width(h, whole=True) < 0.08 for h in halves)
    centres = sorted(float(np.mean(h.pts[:, 0])) for h in halves)
    assert abs(centres[0]) < 0.005 and abs(centres[1] - 0.085) < 0.005


def test_a_set_down_seen_near_the_limit_is_not_believed_laid():
    """Seen within its own check's error of the scorer's 5 cm, the robot cannot tell the object
    is at its slot: it sets it down again (or, without recovery, does not believe it laid)."""
    from breakfast_cli.robot.placing import CHECK_ERROR, SLOT_TOL, set_down_verdict

    assert set_down_verdict(0.01, False) == "laid"
    assert set_down_verdict(SLOT_TOL - CHECK_ERROR - 0.001, False) == "laid"
    assert set_down_verdict(SLOT_TOL - CHECK_ERROR / 2, False) == "doubt"
    assert set_down_verdict(SLOT_TOL + 0.001, False) == "bad" and set_down_verdict(0.01, True) == "bad"
