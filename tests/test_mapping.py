"""The robot's own mapping run: a scan-matching SLAM (small_gicp, gtsam) on its laser and
odometry, the map in map_server's format, and its error against the true floor plan.

The SLAM is tested on records made without physics (a square room ray-cast on a grid, odometry
with a drift in it): the graph must undo the drift and the grid must show the room.  The whole
run (`breakfast map --sim`) is one slow test.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tests_support import require_extra

require_extra("gtsam", "mapping")
require_extra("small_gicp", "mapping")

from breakfast_cli.base.errors import BreakfastError  # noqa: E402
from breakfast_cli.body.sensors import FETCH_LASER, beam_angles  # noqa: E402
from breakfast_cli.house.floor_map import cast_rays, floor_grid  # noqa: E402
from breakfast_cli.house.scene import Scene, Table  # noqa: E402
from breakfast_cli.robot import slam  # noqa: E402


def _room():
    """A 6 x 5 m room with one table's legs off centre (something to match on besides walls)."""
    t = Table("t", "dining", (1.5, 0.8), (0.8, 1.2, 0.75), 0.0, (0.5, 0.8, 0.0), ((0.0, 0.0),))
    return Scene((6.0, 5.0), (0.0, 0.0, 0.0), {"t": t}, {}, "test-room")


def _record(scene, poses, drift=(0.0, 0.0), seed=0):
    """(odometry, scans, truth): a laser ray-cast on the true grid at each pose, with 2 cm noise;
    odometry that scales distance by 1 + drift[0] and adds drift[1] rad per metre of heading."""
    occ, origin = floor_grid(scene, 0.01, height=FETCH_LASER.mount_z)
    rng = np.random.default_rng(seed)
    angles = beam_angles(FETCH_LASER)
    scans, odom = [], [(0.0, 0.0, 0.0)]
    for k, (x, y, t) in enumerate(poses):
        mx, my = x + math.cos(t) * FETCH_LASER.mount_x, y + math.sin(t) * FETCH_LASER.mount_x
        r = cast_rays(occ, origin, 0.01, (mx, my), t + angles, FETCH_LASER.max_range)
        # cast_rays measures from the mount; the SLAM's points add mount_x along the beam's base frame
        scans.append(r + rng.normal(0.0, FETCH_LASER.range_sigma, len(r)))
        if k:
            d = slam._between(poses[k - 1], poses[k])
            dist = math.hypot(d[0], d[1])
            ox, oy, ot = odom[-1]
            step = (d[0] * (1 + drift[0]), d[1] * (1 + drift[0]), d[2] + drift[1] * dist)
            c, s = math.cos(ot), math.sin(ot)
            odom.append((ox + c * step[0] - s * step[1], oy + s * step[0] + c * step[1], ot + step[2]))
    return odom, scans, list(poses)


def _loop(n=120):
    """Round the room twice on an ellipse, facing along the way."""
    out = []
    for k in range(n):
        a = 2 * math.pi * 2 * k / n
        x, y = 1.6 * math.cos(a) - 0.6, 1.2 * math.sin(a)
        out.append((x, y, a + math.pi / 2))
    return out


def test_the_graph_undoes_the_odometrys_drift_and_closes_the_loop():
    scene = _room()
    truth = _loop()
    odom, scans, _ = _record(scene, truth, drift=(0.03, 0.05))
    res = slam.build_map(odom, scans, FETCH_LASER)
    assert res.stats["matched"] == res.stats["keyframes"] - 1 and res.stats["loop_closures"] > 0
    # the map frame is the first pose: compare poses in it
    est = np.array([p[:2] for p in res.poses])
    true = np.array([slam._between(truth[0], truth[k])[:2] for k in res.keyframes])
    raw = np.array([odom[k][:2] for k in res.keyframes])
    slam_err = np.hypot(*(est - true).T)
    odom_err = np.hypot(*(raw - true).T)
    assert odom_err.max() > 0.3  # the drift is real ...
    # ... and the SLAM's poses are within a map cell of the truth on the whole, two at worst
    assert slam_err.mean() < 0.05 and slam_err.max() < 0.1 and slam_err.max() < odom_err.max() / 4


def test_the_grid_shows_walls_free_floor_and_unknown_beyond():
    from breakfast_cli.world.map_error import map_error

    scene = _room()
    truth = _loop(60)
    odom, scans, _ = _record(scene, truth)
    res = slam.build_map(odom, scans, FETCH_LASER)
    img, (ox, oy, _), r = res.image, res.origin, res.resolution
    grid = np.flipud(img).T

    def at(x, y):  # a room point, in the map's frame (the first pose's)
        mx, my, _ = slam._between(truth[0], (x, y, 0.0))
        return int(grid[int((mx - ox) / r), int((my - oy) / r)])

    assert at(0.0, 0.0) == slam.FREE and at(-2.0, 1.5) == slam.FREE
    assert at(3.02, 0.0) == slam.OCCUPIED and at(0.0, -2.52) == slam.OCCUPIED
    assert at(3.6, 0.0) == slam.UNKNOWN  # behind the wall: never seen
    err = map_error(img, res.origin, r, scene, map_in_world=truth[0])
    assert err["surface_distance_m"]["mean"] < r  # within a cell, on the whole
    assert all(abs(v) < r for v in err["wall_offset_m"].values())
    assert abs(err["alignment"]["rotation_deg"]) < 0.5


def test_the_error_report_sees_a_map_that_is_off():
    """The floor plan itself scores near nothing; the same image moved 10 cm scores 10 cm."""
    from breakfast_cli.world.map_error import map_error

    scene = _room()
    occ, origin = floor_grid(scene, 0.05, height=FETCH_LASER.mount_z)
    # the floor plan drawn as a SLAM map: solid beyond the walls unknown, the rest free
    img = np.where(np.flipud(occ.T), slam.OCCUPIED, slam.FREE).astype(np.uint8)
    right = map_error(img, (origin[0], origin[1], 0.0), 0.05, scene)
    moved = map_error(img, (origin[0] + 0.1, origin[1], 0.0), 0.05, scene)
    assert right["surface_distance_m"]["mean"] < 0.03 and abs(right["alignment"]["dx_m"]) < 0.02
    assert moved["wall_offset_m"]["east"] == pytest.approx(right["wall_offset_m"]["east"] + 0.1, abs=0.01)
    assert moved["wall_offset_m"]["west"] == pytest.approx(right["wall_offset_m"]["west"] - 0.1, abs=0.01)
    assert moved["alignment"]["dx_m"] == pytest.approx(-0.1, abs=0.02)


def test_a_record_that_does_not_pair_up_is_a_one_line_error():
    with pytest.raises(BreakfastError, match="one odometry reading per scan"):
        slam.build_map([(0.0, 0.0, 0.0)], [], FETCH_LASER)


def test_without_the_extra_the_error_names_it(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_gtsam(name, *a, **kw):
        if name == "gtsam":
            raise ImportError("no gtsam")
        return real(name, *a, **kw)

    monkeypatch.setattr(builtins, "__import__", no_gtsam)
    with pytest.raises(BreakfastError, match=r"breakfast-cli\[mapping\]"):
        slam._libraries()


def test_map_wants_sim_and_a_writable_out(run, tmp_path):
    assert "--sim" in run("map", code=2).stderr
    f = tmp_path / "file"
    f.write_text("x")
    assert "--out" in run("map", "--sim", "--out", f, code=2).stderr  # before any driving
    assert "household" in run("map", "--sim", "--household", "nowhere", code=2).stderr


@pytest.mark.slow
def test_breakfast_map_sim_writes_a_map_server_map_and_its_error(run, tmp_path):
    from breakfast_cli.house.site import _pgm
    from breakfast_cli.base.yamlio import parse_yaml

    out = tmp_path / "site"
    out.mkdir()
    (out / "tables.yaml").write_text("kept: true\n")
    doc = run.json("map", "--sim", "--household", "tidy", "--out", out)
    meta = parse_yaml((out / "map.yaml").read_text(), "map.yaml")
    assert meta["source"] == "mapping run" and meta["resolution"] == 0.05 and meta["image"] == "map.pgm"
    assert "breakfast map --sim --household tidy" in (out / "map.yaml").read_text()
    img = _pgm((out / "map.pgm").read_bytes(), "map.pgm")
    assert set(np.unique(img)) <= {slam.OCCUPIED, slam.FREE, slam.UNKNOWN}
    assert (out / "tables.yaml").read_text() == "kept: true\n"  # the rest of the directory stays
    assert doc["slam"]["loop_closures"] > 0 and doc["drive"]["distance_m"] > 10
    # the map is a map of this house: its walls where the house's are, to within a few cells
    assert doc["error"]["surface_distance_m"]["mean"] < 0.1
    assert abs(doc["error"]["alignment"]["rotation_deg"]) < 2.0
    assert doc["timing"]["cpu_seconds"]["mapping"] > 0 and doc["timing"]["cpu_seconds"]["drive"] > 0
