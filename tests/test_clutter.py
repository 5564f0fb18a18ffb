"""The robot in clutter: its obstacle map, grasps chosen for clearance, a second look from
elsewhere, look-alikes caught before the grasp, and its own note when nothing is free.

Every scene here is small (one or two objects, a few distractors) and built for the test
(breakfast_cli.world.layouts), never the shipped cluttered household's positions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.scene import load_scene
from breakfast_cli.world.layouts import cluttered_layout, fixed_layout, write_layout

CATALOG = load_catalog()


def _bottle(name, at, height=0.25, radius=0.03, table="kitchen-1"):
    return {"name": name, "table": table, "at": list(at), "shape": "cylinder",
            "size": [2 * radius, 2 * radius, height], "colour": [0.2, 0.35, 0.15], "mass": 0.6}


def _run(tmp_path, objects, distractors, items, seed, detect=None):
    from breakfast_cli.sessions.episode import run_setup

    path = write_layout(fixed_layout(objects, distractors), tmp_path / f"scene-{seed}.yaml")
    scene = load_scene(path, CATALOG)
    return run_setup(items, seed=seed, catalog=CATALOG, scene=scene, detect=detect)


# -- the obstacle map, on its own ---------------------------------------------------------------
def _frame_of_box(centre, half, eye=(2.2, -1.8, 1.4)):
    """A synthetic depth frame of one box on kitchen-1 (tidy map) from a camera looking at it."""
    from breakfast_cli.body.camera import CameraPose, Frame, Intrinsics

    intr = Intrinsics(160, 120, 138.6, 138.6)
    target = np.array([3.0, -1.8, 0.75])
    fwd = target - np.array(eye)
    pose = CameraPose.from_eye_forward_up(eye, fwd, (0, 0, 1))
    v, u = np.mgrid[0:intr.height, 0:intr.width]
    rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones_like(u, float)], -1).reshape(-1, 3)
    dirs = rays @ pose.R.T
    o = np.asarray(eye, float)
    depth = np.zeros(len(dirs))
    lo, hi = np.asarray(centre) - half, np.asarray(centre) + half
    for i, d in enumerate(dirs):
        t_table = (0.75 - o[2]) / d[2] if d[2] < 0 else np.inf
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - o) / d, (hi - o) / d
        tn, tf = np.max(np.minimum(t1, t2)), np.min(np.maximum(t1, t2))
        t = tn if tn <= tf and tn > 0 else np.inf
        t = min(t, t_table)
        if np.isfinite(t):
            depth[i] = (t * d) @ pose.R[:, 2]
    return Frame(np.zeros((intr.height, intr.width, 3), np.uint8), depth.reshape(intr.height, intr.width).astype(np.float32),
                 pose, intr)


@pytest.mark.slow
def test_obstacle_map_marks_what_it_sees_and_clears_what_has_gone():
    from breakfast_cli.robot.occupancy import ObstacleMap

    scene = load_scene(None, CATALOG)
    omap = ObstacleMap(scene)
    centre, half = np.array([2.9, -1.8, 0.85]), np.array([0.03, 0.03, 0.1])
    omap.integrate(_frame_of_box(centre, half))
    pts = omap.occupied_points("kitchen-1")
    assert len(pts) > 20
    # what it marked is on the box's visible faces, not on the table top
    assert np.all(np.abs(pts[:, :2] - centre[:2]) < 0.06) and pts[:, 2].min() > 0.75
    assert omap.hits([centre + [-0.03, 0, 0]]).all() and not omap.hits([[2.9, -1.5, 0.85]]).any()
    # the box is taken away: looking again clears it (rays now end on the table behind it)
    for _ in range(6):
        omap.integrate(_frame_of_box(centre + [0, 0.5, 0], half))
    assert not omap.hits([centre + [-0.03, 0, 0]]).any()
    # a recognised object's own points are left out of the map
    fresh = ObstacleMap(scene)
    fresh.integrate(_frame_of_box(centre, half), explained=[(tuple(centre), 0.045, 0.2)])
    assert len(fresh.occupied_points()) == 0


def test_obstacle_queries_read_every_grid_a_point_falls_in():
    """hits() skips a table's grid when no point comes near it: the answers are those of
    looking each point up in every grid, for points near one table, between tables, and
    spread over the room."""
    from breakfast_cli.robot.occupancy import L_OCC, ObstacleMap

    omap = ObstacleMap(load_scene(catalog=CATALOG))
    rng = np.random.default_rng(5)
    for g in omap.grids.values():
        g.logodds[:] = np.where(rng.random(g.shape) < 0.05, L_OCC + 1.0, 0.0)
    grids = list(omap.grids.values())
    for k in range(300):
        g = grids[k % len(grids)]
        centre = g.origin + rng.uniform(-0.2, 1.2, 3) * np.array(g.shape) * 0.01
        pts = centre + rng.normal(0.0, [0.01, 0.2, 3.0][k % 3], (50, 3))
        want = np.zeros(len(pts), bool)
        for grid in grids:
            ijk, inside = grid.index(pts)
            k_in = ijk[inside]
            want[inside] |= (grid.logodds > L_OCC)[k_in[:, 0], k_in[:, 1], k_in[:, 2]]
        assert np.array_equal(omap.hits(pts, inflated=False), want)
    assert not omap.hits(np.empty((0, 3))).any()


def test_grasp_candidates_avoid_the_side_with_something_beside_it():
    from breakfast_cli.robot.clearance import grasp_axis, grasp_candidates, grasp_obstruction
    from breakfast_cli.robot.occupancy import ObstacleMap

    scene = load_scene(None, CATALOG)
    omap = ObstacleMap(scene)
    cup = CATALOG.get("cup")
    at = (2.8, -1.8, 0.75 + cup.size[2] / 2)
    # a bottle 2.5 cm from the cup on its left (the robot faces +x): where lateral fingers go
    omap.integrate(_frame_of_box((2.8, -1.8 + 0.095, 0.875), np.array([0.03, 0.03, 0.125])))
    cands = grasp_candidates(cup, at, None, 0.75, 0.0)
    assert grasp_axis(cands[0]) == "lateral" and grasp_obstruction(omap, cands[0]) > 2
    free = [c for c in cands if grasp_obstruction(omap, c) == 0]
    assert free and all(grasp_axis(c) != "lateral" for c in free)


def test_fused_detections_weigh_lookalikes_at_one_place_and_views_go_where_nothing_was_seen():
    from types import SimpleNamespace

    from breakfast_cli.robot.navigation import Navigator
    from breakfast_cli.robot.occupancy import ObstacleMap
    from breakfast_cli.robot.views import (DECIDE_MARGIN, FusedDetections, base_view_candidates, lookalikes,
                                           next_best_view)

    assert lookalikes(CATALOG, "milk") == ["juice"] and lookalikes(CATALOG, "honey") == ["jam"]
    assert lookalikes(CATALOG, "cup") == []  # the mug is its size, not its colour
    det = lambda label, score, x: SimpleNamespace(label=label, score=score, box=(0, 0, 1, 1), position=(x, 0.0, 0.85))  # noqa: E731
    fused = FusedDetections()
    fused.add([det("milk", 0.9, 2.80), det("juice", 0.9, 2.90)], 0)
    fused.add([det("juice", 0.9, 2.805)], 1)  # the same place, now read as juice
    track, margin = fused.decide("milk", ["juice"])
    assert track is not None and margin < DECIDE_MARGIN and len(fused.tracks) == 2
    fused.add([det("milk", 0.95, 2.80)], 2)
    fused.add([det("milk", 0.95, 2.80)], 3)
    track, margin = fused.decide("milk", ["juice"])
    assert margin > 0 and abs(track.position[0] - 2.80) < 0.01
    # a place a close look rejected is passed over
    assert fused.decide("milk", ["juice"], exclude=[(2.80, 0.0, 0.85)])[0] is None

    scene = load_scene(None, CATALOG)
    omap = ObstacleMap(scene)
    table = scene.tables["kitchen-1"]
    omap.grids["kitchen-1"].seen[:, : omap.grids["kitchen-1"].seen.shape[1] // 2] = True  # its -y half seen
    cands = base_view_candidates(table, Navigator(scene))
    best = next_best_view(omap, table, cands, visited=[table.approach])
    assert best is not None and best[1] > table.approach[1]  # towards the half it has not seen
    assert next_best_view(omap, table, cands, visited=[table.approach] + cands) is None


# -- whole setups ----------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_distractor_beside_the_grasp_is_never_touched(tmp_path, seed):
    """A tall bottle 2.5 cm from the cup, where the usual (lateral) fingers would close: over
    several seeds (layout jitter, sensor noise) the robot grasps round it and never touches it."""
    objects = {"cup": ("kitchen-1", (-0.20, 0.0), 0.0)}
    r = _run(tmp_path, objects, [_bottle("bottle", (-0.20, 0.097))], ["cup"], seed)
    doc = r.to_json()
    assert doc["contacts"]["distractors"] == 0 and doc["contacts"]["moved"] == 0, r.log
    cup = doc["objects"][0]
    assert cup["delivered"], r.log
    assert cup["grasp"]["axis"] != "lateral" and cup["grasp"]["approach"] == "top"


@pytest.mark.slow
def test_a_hidden_object_is_found_by_a_second_view(tmp_path):
    """The honey stands behind a tall, wide tin as seen from the table's approach pose: the
    head's scan does not see it; a base view further along the table does."""
    # camera near (2.15, -1.8, 1.45); the honey at the table's far side, 0.38 m along; the tin
    # on the line of sight, nearer the robot
    honey = (0.12, -0.38)
    tin = {"name": "tin", "table": "kitchen-1", "at": [-0.14, -0.22], "shape": "box", "size": [0.14, 0.20, 0.30],
           "colour": [0.6, 0.1, 0.1], "mass": 0.8}
    r = _run(tmp_path, {"honey": ("kitchen-1", honey, 0.0)}, [tin], ["honey"], 0)
    log = "\n".join(r.log)
    assert "look: no honey in view 1" in log and "from elsewhere along kitchen-1" in log, log
    o = r.to_json()["objects"][0]
    assert o["views"] > 6 and not o["pe"], log


@pytest.mark.slow
def test_a_lookalike_swap_is_caught_before_the_grasp(tmp_path):
    """A detector that names milk juice and juice milk when it sees them from afar (the scan's
    320x240 frames): the close look at 640x480 sees what stands there, and the robot never closes
    its fingers on the juice."""
    from breakfast_cli.sessions.episode import default_detector

    base = default_detector(CATALOG)
    swap = {"milk": "juice", "juice": "milk"}

    def confused(rgb, depth, intr, pose):
        dets = base(rgb, depth, intr, pose)
        if rgb.shape[1] <= 320:
            for d in dets:
                d.label = swap.get(d.label, d.label)
        return dets

    objects = {"milk": ("kitchen-1", (-0.20, -0.10), 0.0), "juice": ("kitchen-1", (-0.20, 0.10), 0.0)}
    r = _run(tmp_path, objects, [], ["milk"], 0, detect=confused)
    log = "\n".join(r.log)
    # caught at the close look: the juice where it was thought (the milk seen beside it or not)
    assert "that is the juice, not the milk" in log or "the juice stands where it was thought" in log, log
    assert r.to_json()["contacts"]["other_objects"] == 0, log  # its fingers never closed on the juice


@pytest.mark.slow
def test_an_object_walled_in_gets_the_robots_note_not_a_hang(tmp_path):
    """Honey with tins close round it on every side, lower than the jar so that its top is plainly
    seen (taller ones hide it: then the robot says it never saw it): no grasp is free from any
    view; the robot says so and the setup ends inside its budget."""
    at = (-0.15, 0.0)
    ring = [_bottle(f"b{k}", (at[0] + 0.078 * math.cos(a), at[1] + 0.078 * math.sin(a)), height=0.10, radius=0.03)
            for k, a in enumerate(np.linspace(0, 2 * math.pi, 6, endpoint=False))]
    r = _run(tmp_path, {"honey": ("kitchen-1", at, 0.0)}, ring, ["honey"], 0)
    o = r.to_json()["objects"][0]
    assert not o["delivered"]
    assert "no collision-free grasp of the honey" in o["note"], r.log
    assert r.to_json()["contacts"]["distractors"] == 0, r.log


def test_the_layout_generator_draws_other_households_that_load(tmp_path):
    a = cluttered_layout(11, CATALOG, ("milk", "juice", "cup", "honey"), distractors=5)
    b = cluttered_layout(12, CATALOG, ("milk", "juice", "cup", "honey"), distractors=5)
    assert a != b and a == cluttered_layout(11, CATALOG, ("milk", "juice", "cup", "honey"), distractors=5)
    scene = load_scene(write_layout(a, tmp_path / "a.yaml"), CATALOG)
    assert set(scene.objects) == {"milk", "juice", "cup", "honey"} and len(scene.distractors) >= 3
