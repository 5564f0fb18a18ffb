"""Localisation (issue 13, part 1): the floor map, the laser, wheel odometry and the particle filter.

The map must agree with the PyBullet world the laser scans; the laser must not see the robot's
own base; odometry must drift more the further the robot drives; the filter must find the true
pose from a wrong start and keep it along a driven route where odometry alone drifts; and all
of it must be the same for the same seed.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import pybullet as p  # noqa: E402

from breakfast_cli.house import floor_map as fm  # noqa: E402
from breakfast_cli.house import geometry as house_geometry  # noqa: E402
from breakfast_cli.house.scene import load_scene  # noqa: E402
from breakfast_cli.robot.localisation import LikelihoodField, Localiser, ParticleFilter  # noqa: E402
from breakfast_cli.robot.navigation import Navigator  # noqa: E402
from breakfast_cli.robot.routes import drive_route, setup_route  # noqa: E402
from breakfast_cli.world import world as sim_world  # noqa: E402
from breakfast_cli.world.body import RobotBody as Robot  # noqa: E402
from breakfast_cli.world.laser import FETCH_LASER, beam_angles, scan  # noqa: E402
from breakfast_cli.world.odometry import FETCH_SLIP, WheelOdometry  # noqa: E402

EXACT = dataclasses.replace(FETCH_LASER, range_sigma=0.0)
POSES = [(0.0, 0.0, 0.0), (1.5, -1.0, 0.7), (-1.2, 1.3, 2.5), (2.05, 1.8, 0.0), (-1.55, 0.0, math.pi)]


@pytest.fixture(scope="module")
def world():
    with sim_world.open_world(settle=0.0) as w:
        yield w


@pytest.fixture(scope="module")
def field(world):
    return LikelihoodField.from_scene(world.scene, FETCH_LASER)


def _mount(pose, spec=FETCH_LASER):
    return (pose[0] + spec.mount_x * math.cos(pose[2]), pose[1] + spec.mount_x * math.sin(pose[2]))


# -- the map ----------------------------------------------------------------------------------
def test_map_constants_are_the_worlds():
    assert (fm.LEG, fm.WALL_THICKNESS, fm.TABLE_TOP_THICKNESS) == \
        (house_geometry.LEG, house_geometry.WALL_THICKNESS, house_geometry.TABLE_TOP_THICKNESS)


def test_map_raster_agrees_with_the_world(world):
    """Noise-free laser rays in PyBullet against rays marched on a 1 cm raster of the map."""
    res = 0.01
    occ, origin = fm.rasterise(fm.laser_obstacles(world.scene), res, fm.map_bounds(world.scene))
    robot = Robot(world.client, start=POSES[0])
    try:
        for pose in POSES[:3]:
            robot.reset(pose)
            truth = scan(world.client, pose, EXACT, np.random.default_rng(0), ignore_body=robot.body)
            mapped = fm.cast_rays(occ, origin, res, _mount(pose), pose[2] + beam_angles(EXACT), EXACT.max_range)
            diff = np.abs(truth - mapped)
            assert np.median(diff) < 0.01, pose
            # only rays grazing a leg's corner may disagree
            assert np.mean(diff < 0.03) > 0.98, (pose, np.sort(diff)[-10:])
    finally:
        p.removeBody(robot.body, physicsClientId=world.client)


def test_a_table_below_the_laser_is_seen_whole():
    scene = load_scene()
    legs = fm.laser_obstacles(scene)
    assert len(legs) == 4 + 4 * len(scene.tables)
    low = dataclasses.replace(scene, tables={n: dataclasses.replace(t, size=(t.size[0], t.size[1], 0.25))
                                             for n, t in scene.tables.items()})
    tops = fm.laser_obstacles(low, height=FETCH_LASER.mount_z)
    assert len(tops) == 4 + len(scene.tables)


# -- the laser --------------------------------------------------------------------------------
def test_laser_looks_through_its_own_base_but_sees_another_robot(world):
    pose = (0.0, 0.0, 0.3)
    without = scan(world.client, pose, EXACT, np.random.default_rng(0))
    me = Robot(world.client, start=pose)
    other = None
    try:
        with_me = scan(world.client, pose, EXACT, np.random.default_rng(0), ignore_body=me.body)
        assert np.allclose(with_me, without, atol=1e-6)
        assert with_me.min() > 1.0  # the nearest obstacle from the middle of the room is metres away
        # a second robot 1 m ahead is an obstacle like any other: its base's edge is 0.505 m from the mount
        other = Robot(world.client, start=(math.cos(0.3), math.sin(0.3), 0.0))
        ahead = scan(world.client, pose, EXACT, np.random.default_rng(0), ignore_body=me.body)
        centre = len(ahead) // 2
        assert ahead[centre] == pytest.approx(1.0 - EXACT.mount_x - 0.26, abs=0.01)
        # and ignoring a body means looking right through it (the rays are cast on beyond it)
        through = scan(world.client, pose, EXACT, np.random.default_rng(0), ignore_body=other.body)
        assert np.allclose(through, without, atol=1e-3)
    finally:
        for r in (me, other):
            if r is not None:
                p.removeBody(r.body, physicsClientId=world.client)


def test_laser_noise_is_seeded_and_as_the_datasheet_says(world):
    pose = POSES[1]
    a = scan(world.client, pose, FETCH_LASER, np.random.default_rng(7))
    b = scan(world.client, pose, FETCH_LASER, np.random.default_rng(7))
    c = scan(world.client, pose, FETCH_LASER, np.random.default_rng(8))
    exact = scan(world.client, pose, EXACT, np.random.default_rng(7))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert len(a) == FETCH_LASER.beams == 661
    assert np.std(a - exact) == pytest.approx(FETCH_LASER.range_sigma, rel=0.15)


def test_casting_only_the_filters_beams_reads_what_the_full_scan_reads(world):
    """The filter's 30 beams cast alone read exactly what a full 661-beam scan reads there, the
    random stream moves on alike (the next scan is the same too), and the filter weighs both
    scans to the same particles, so casting fewer rays cannot change a run."""
    me = Robot(world.client, start=POSES[1])
    try:
        pf = ParticleFilter(None, FETCH_LASER, np.random.default_rng(0), POSES[1], (0.1, 0.1, 0.1), 50)
        k = pf.read_beams()
        assert len(k) == 30 and k[0] == 0 and k[-1] == FETCH_LASER.beams - 1
        for pose in POSES:
            full_rng, few_rng = np.random.default_rng(3), np.random.default_rng(3)
            for _ in range(2):
                full = scan(world.client, pose, FETCH_LASER, full_rng, ignore_body=me.body)
                few = scan(world.client, pose, FETCH_LASER, few_rng, ignore_body=me.body, beams=k)
                assert np.array_equal(few[k], full[k])
                assert np.isnan(np.delete(few, k)).all()
                assert np.array_equal(pf.beams(few), pf.beams(full)) and np.array_equal(pf.beams(full), k)
    finally:
        p.removeBody(me.body, physicsClientId=world.client)


def test_a_sensor_observer_gets_whole_scans_and_the_robot_what_it_asked_for():
    """The port's laser casts the filter's beams alone; a recording watching the sensors is
    handed every beam, and the robot's reading is the same as with nobody watching."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.sessions.episode import build_hardware
    from breakfast_cli.world.driver import serve_hardware

    class Watcher:
        def __init__(self):
            self.scans = []

        def on_sensor(self, t, kind, data):
            if kind == "scan":
                self.scans.append(data["ranges"])

    catalog = load_catalog()
    k = ParticleFilter(None, FETCH_LASER, np.random.default_rng(0), POSES[0], (0.1, 0.1, 0.1), 10).read_beams()
    got = {}
    for watched in (False, True):
        watcher = Watcher()
        with sim_world.open_world(load_scene(catalog=catalog), catalog, seed=4, settle=0.0) as w:
            _, hw, _, _ = build_hardware(w, "realistic", 4, 0, observers=[watcher] if watched else [])
            port = serve_hardware(hw)
            try:
                got[watched] = [port.laser_scan(k) for _ in range(2)] + [port.laser_scan()]
            finally:
                port.close()
        if watched:
            assert len(watcher.scans) == 3 and all(np.isfinite(s).all() for s in watcher.scans)
            for seen, mine in zip(watcher.scans, got[True]):
                assert np.array_equal(seen[k], mine[k])
    for a, b in zip(got[False], got[True]):
        assert np.array_equal(a, b, equal_nan=True)
    assert np.isnan(np.delete(got[False][0], k)).all() and np.isfinite(got[False][2]).all()


def test_the_filter_skips_beams_that_returned_nothing(field):
    pf = ParticleFilter(field, FETCH_LASER, np.random.default_rng(0), POSES[0], (0.1, 0.1, 0.1), 50)
    k = pf.read_beams()
    r = np.full(FETCH_LASER.beams, 2.0)
    r[k[:5]] = FETCH_LASER.max_range  # nothing came back on five of its beams
    r[k[5]] = np.nan
    assert list(pf.beams(r)) == list(k[6:])


def test_no_return_reads_max_range():
    empty = p.connect(p.DIRECT)
    try:
        r = scan(empty, (0.0, 0.0, 0.0), FETCH_LASER, np.random.default_rng(0))
    finally:
        p.disconnect(physicsClientId=empty)
    assert np.all(r == FETCH_LASER.max_range)


# -- odometry ---------------------------------------------------------------------------------
def _drive_odometry(seed, metres, step=0.01):
    """A straight drive with a gentle weave (so wheels and turning both count)."""
    odo = WheelOdometry((0.0, 0.0, 0.0), FETCH_SLIP, np.random.default_rng(seed))
    x = y = yaw = 0.0
    errors = {}
    for k in range(1, int(round(metres / step)) + 1):
        yaw = 0.2 * math.sin(k * step)
        x += step * math.cos(yaw)
        y += step * math.sin(yaw)
        o = odo.update((x, y, yaw))
        errors[round(k * step, 6)] = math.hypot(o[0] - x, o[1] - y)
    return errors, odo


def test_odometry_drift_grows_with_distance_and_is_seeded():
    runs = [_drive_odometry(seed, 8.0)[0] for seed in range(12)]
    at = {d: np.mean([r[d] for r in runs]) for d in (1.0, 4.0, 8.0)}
    assert 0 < at[1.0] < at[4.0] < at[8.0]
    assert at[8.0] > 0.02  # centimetres after a few metres: wheels are not perfect
    assert at[8.0] < 0.8  # but not wildly off either (< 10 % of the distance)
    assert _drive_odometry(3, 2.0)[0] == _drive_odometry(3, 2.0)[0]
    assert _drive_odometry(3, 2.0)[0] != _drive_odometry(4, 2.0)[0]


def test_odometry_slip_drawn_in_blocks_is_the_stream_drawn_two_at_a_time():
    """The slip normals are taken ahead in blocks: the readings are those of drawing each
    update's two normals when it comes (standing still draws none)."""

    class TwoAtATime(WheelOdometry):
        def _slip(self):
            n = self.rng.normal(0.0, 1.0, 2)
            return n[0], n[1]

    rng = np.random.default_rng(11)
    poses = [(0.0, 0.0, 0.0)]
    for i in range(3000):  # drive, turn, and stand still now and then
        x, y, t = poses[-1]
        v, w = (0.0, 0.0) if i % 7 == 0 else rng.uniform(-0.02, 0.02, 2)
        poses.append((x + v * math.cos(t), y + v * math.sin(t), t + w))
    a = WheelOdometry(poses[0], FETCH_SLIP, np.random.default_rng(1), slip_rng=np.random.default_rng(2))
    b = TwoAtATime(poses[0], FETCH_SLIP, np.random.default_rng(1), slip_rng=np.random.default_rng(2))
    assert [a.update(p_) for p_ in poses[1:]] == [b.update(p_) for p_ in poses[1:]]


def test_odometry_standing_still_does_not_drift_and_turning_does():
    odo = WheelOdometry((1.0, 2.0, 0.5), FETCH_SLIP, np.random.default_rng(0))
    for _ in range(100):  # the odometry's own origin, not the true pose
        assert odo.update((1.0, 2.0, 0.5)) == (0.0, 0.0, 0.0)
    yaw = 0.5
    for _ in range(400):  # four full turns in place
        yaw += 2 * math.pi / 100
        o = odo.update((1.0, 2.0, yaw))
    heading_error = abs((o[2] - (yaw - 0.5) + math.pi) % (2 * math.pi) - math.pi)
    assert heading_error > math.radians(0.1)
    # the wheelbase error is the main source: about (E_b - 1) of the angle turned
    assert heading_error == pytest.approx(abs(odo.e_b - 1) * 8 * math.pi, rel=0.5, abs=math.radians(2))


# -- the filter --------------------------------------------------------------------------------
def test_filter_converges_from_a_wrong_start(world, field):
    robot = Robot(world.client, start=POSES[0])
    try:
        for k, truth in enumerate(POSES):
            robot.reset(truth)
            rng = np.random.default_rng(k)
            start = (truth[0] + 0.2 * math.cos(k), truth[1] + 0.2 * math.sin(k), truth[2] + math.radians(5))
            pf = ParticleFilter(field, FETCH_LASER, rng, start, (0.2, 0.2, 0.1), 500)
            for _ in range(8):
                pf.correct(scan(world.client, truth, FETCH_LASER, rng, ignore_body=robot.body))
            x, y, yaw = pf.estimate()
            assert math.hypot(x - truth[0], y - truth[1]) < 0.03, (truth, (x, y, yaw))
            assert abs((yaw - truth[2] + math.pi) % (2 * math.pi) - math.pi) < math.radians(1.0)
            assert max(pf.spread()[:2]) < 0.03
    finally:
        p.removeBody(robot.body, physicsClientId=world.client)


def _synthetic_scans(scene, pose, n, seed):
    """Scans marched on the map raster with seeded noise (no physics needed)."""
    occ, origin = fm.rasterise(fm.laser_obstacles(scene), 0.01, fm.map_bounds(scene))
    exact = fm.cast_rays(occ, origin, 0.01, _mount(pose), pose[2] + beam_angles(FETCH_LASER), FETCH_LASER.max_range)
    rng = np.random.default_rng(seed)
    return [np.where(exact < FETCH_LASER.max_range, exact + rng.normal(0, FETCH_LASER.range_sigma, exact.shape),
                     exact) for _ in range(n)]


def test_localiser_is_deterministic_and_survives_an_empty_scan():
    scene = load_scene()
    truth = (0.3, -0.4, 0.2)
    scans = _synthetic_scans(scene, truth, 4, seed=1)

    def run(seed):
        loc = Localiser(scene, FETCH_LASER, np.random.default_rng(seed), (0.4, -0.3, 0.25))
        out = []
        for k, r in enumerate(scans):
            loc.on_odometry((0.4 + 0.01 * k, -0.3, 0.25))
            loc.on_scan(r)
            out.append(loc.pose())
        return out, loc

    a, loc = run(5)
    b, _ = run(5)
    c, _ = run(6)
    assert a == b and a != c
    assert math.hypot(a[-1][0] - truth[0] - 0.03, a[-1][1] - truth[1]) < 0.05
    before = loc.pose()
    loc.on_odometry((0.43, -0.3, 0.25))  # standing still
    assert loc.pf.correct(np.full(FETCH_LASER.beams, FETCH_LASER.max_range)) is False
    loc.on_scan(np.full(FETCH_LASER.beams, FETCH_LASER.max_range))  # a blind scan: nothing changes much
    assert math.dist(loc.pose()[:2], before[:2]) < 0.02
    settled = loc.pose()
    with pytest.raises(ValueError):
        loc.on_scan(np.ones(10))
    assert loc.pose() == settled


def test_tracking_along_a_driven_route_beats_odometry():
    """The realistic robot drives by its own estimate from the start to the milk on kitchen-1
    and on to its dining slot; the test (not the robot) compares belief and truth at every
    stop, beside dead reckoning on the same odometry."""
    from breakfast_cli.robot.estimator import OdometryLocaliser
    from breakfast_cli.sessions.episode import robot_in

    seed = 0
    stops = []
    with sim_world.open_world(seed=seed, settle=0.0) as w, robot_in(w, "realistic", seed) as (body, hw, _, robot):
        robot.set_time_step(1 / 120)
        dead = OdometryLocaliser(w.scene.robot_start)
        step = robot.step

        def stepped(*a, **k):
            step(*a, **k)
            dead.on_motion(hw)

        robot.step = stepped

        def stop(kind):
            truth = body.true_base_pose()
            stops.append((kind, math.dist(robot.base_pose()[:2], truth[:2]), math.dist(dead.pose()[:2], truth[:2])))

        robot.step(0.5)
        results = drive_route(robot, Navigator(w.scene), setup_route(w.scene, ["milk"]), on_stop=stop)
        assert robot.localiser.scans > 10
    assert all(r.ok for r in results if r is not None)
    err = np.array([s[1] for s in stops])
    odo_err = np.array([s[2] for s in stops])
    assert err.max() < 0.05
    waited = [s[1] for s in stops if s[0] == "wait"]
    # standing at a table, the no-motion updates refine the belief, down to what this robot's
    # laser can tell: its systematic range error moves every wall it sees by the same amount
    from breakfast_cli.world.flaws import RobotFlaws

    assert max(waited) < 0.02 + abs(RobotFlaws.from_seed(0).laser_range_bias)
    assert odo_err.max() > 2 * err.max()  # odometry alone drifts further


def test_robot_side_never_imports_the_simulator():
    probe = ("import json, sys; import breakfast_cli.robot.localisation; "
             "print(json.dumps(sorted(m for m in sys.modules if m == 'pybullet' or m.startswith('breakfast_cli.world'))))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == []
