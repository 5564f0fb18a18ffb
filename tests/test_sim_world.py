"""The PyBullet household: every object has a model, rests on its table, and the camera agrees
with its own pinhole model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import SHAPES, load_catalog
from breakfast_cli.house.resources import SCENES_DIR
from breakfast_cli.house.scene import load_scene
from breakfast_cli.world.objects import object_parts, wall_thickness

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped

from breakfast_cli.body.camera import FETCH_HEAD, head_camera_pose, look_at, project
from breakfast_cli.world.camera import render_rgbd  # noqa: E402
from breakfast_cli.world.world import open_world  # noqa: E402

CATALOG = load_catalog()


def test_every_catalog_object_has_a_model():
    for obj in CATALOG.objects:
        parts = object_parts(obj)
        assert parts, obj.name
        # the model fits the catalog bounding box
        for part in parts:
            if part.geom == "box":
                c, sn = math.cos(part.yaw), math.sin(part.yaw)
                reach = max(math.hypot(part.pos[0] + c * dx - sn * dy, part.pos[1] + sn * dx + c * dy)
                            for dx in (-part.dims[0], part.dims[0]) for dy in (-part.dims[1], part.dims[1]))
                if len(parts) == 1:  # a plain box is exactly its catalog extents
                    assert np.allclose(np.array(part.dims) * 2, obj.size), obj.name
                    continue
                assert abs(part.pos[2]) + part.dims[2] <= obj.size[2] / 2 + 1e-6, obj.name
            elif part.geom == "cylinder":
                reach = math.hypot(part.pos[0], part.pos[1]) + part.dims[0]
                assert abs(part.pos[2]) + part.dims[1] / 2 <= obj.size[2] / 2 + 1e-6, obj.name
            else:
                reach = part.dims[0] if part.geom == "sphere" else part.dims[1] / 2 + part.dims[0]
            assert reach <= max(obj.size[:2]) / 2 * 1.06 + 1e-6, obj.name
    assert set(SHAPES) >= {o.shape for o in CATALOG.objects}


def test_containers_are_hollow_with_real_walls():
    for obj in CATALOG.objects:
        if obj.shape != "hollow_cylinder":
            continue
        parts = object_parts(obj)
        walls = [p for p in parts if p.geom == "box"]
        assert len(walls) >= 8, obj.name
        t = wall_thickness(obj)
        assert 0.002 <= t <= 0.008
        # the inside is empty: no part covers the centre above the bottom
        bottom = [p for p in parts if p.geom == "cylinder"]
        assert len(bottom) == 1 and bottom[0].dims[1] < obj.size[2] / 4


def test_every_scene_file_loads_and_every_object_rests_on_its_table():
    for path in sorted(SCENES_DIR.glob("*.yaml")):
        scene = load_scene(path, CATALOG)
        with open_world(scene, CATALOG, seed=3, settle=0) as world:
            start = {n: world.object_pose(n)[0] for n in scene.objects}
            world.step(1.0)
            for name, place in scene.objects.items():
                pos = world.object_pose(name)[0]
                assert world.on_table(name) == place.table, (path.name, name, pos)
                assert math.dist(pos, start[name]) < 0.01, (path.name, name)  # nothing slid or exploded
                # upright: resting at its half height above the top
                top = world.table_top_z(place.table)
                assert abs(pos[2] - top - CATALOG.get(name).size[2] / 2) < 0.005, (name, pos)


def test_jitter_is_seeded():
    scene = load_scene(catalog=CATALOG)
    with open_world(scene, CATALOG, seed=1, settle=0) as w:
        a = {n: w.object_pose(n)[0] for n in w.bodies}
    with open_world(scene, CATALOG, seed=1, settle=0) as w:
        b = {n: w.object_pose(n)[0] for n in w.bodies}
    with open_world(scene, CATALOG, seed=2, settle=0) as w:
        c = {n: w.object_pose(n)[0] for n in w.bodies}
    assert a == b
    assert a != c


def test_place_on_dining_and_bad_input():
    with open_world(seed=0) as world:
        placed = world.place_on_dining(["milk", "cup", "plate"], np.random.default_rng(0))
        assert set(placed) == {"milk", "cup", "plate"}
        world.step(0.5)
        for name in placed:
            assert world.on_table(name) == "dining", name
        with pytest.raises(BreakfastError, match="unknown object"):
            world.place_on_dining(["milk", "toast"])
        with pytest.raises(BreakfastError, match="do not fit"):
            world.place_on_dining(CATALOG.names[:10])


def test_hollow_cup_holds_a_small_object():
    """A cup is a container: an apple dropped in stays in it, below the rim."""
    with open_world(seed=0, settle=0) as world:
        (x, y, z), _ = world.object_pose("bowl")
        world.set_object_pose("apple", (x, y, z + 0.1))
        world.step(1.5)
        (ax, ay, az), _ = world.object_pose("apple")
        assert math.hypot(ax - x, ay - y) < 0.05
        assert az < z + CATALOG.get("bowl").size[2] / 2 + 0.03  # inside, not on a lid


def test_camera_projection_matches_the_render():
    with open_world(seed=0) as world:
        t = world.table("kitchen-2")
        pan, tilt = look_at(t.approach, (t.center[0], t.center[1], t.size[2]), 0.2)
        pose = head_camera_pose(t.approach, pan, tilt, 0.2)
        u, v, z = project(pose, FETCH_HEAD, [(t.center[0], t.center[1], t.size[2])])[0]
        assert abs(u - FETCH_HEAD.cx) < 1 and abs(v - FETCH_HEAD.cy) < 1
        frame = render_rgbd(world.client, pose, seed=0, noise=False, labels=True)
        assert frame.rgb.shape == (480, 640, 3) and frame.depth.shape == (480, 640)
        # the rendered depth at the image centre is the distance to the (empty) dining table top
        d = world.table("dining")
        dpose = head_camera_pose(d.approach, *look_at(d.approach, (*d.center, d.size[2]), 0.2), 0.2)
        dz = project(dpose, FETCH_HEAD, [(*d.center, d.size[2])])[0][2]
        assert abs(render_rgbd(world.client, dpose, noise=False).depth[240, 320] - dz) < 0.005
        # every visible object's mask contains the projection of its top centre
        for name in ("orange", "apple", "yogurt"):
            (x, y, zc), _ = world.object_pose(name)
            top = (x, y, zc + CATALOG.get(name).size[2] / 2 - 0.003)
            pu, pv, _ = project(pose, FETCH_HEAD, [top])[0]
            if 0 <= pu < 640 and 0 <= pv < 480:
                ys, xs = np.nonzero(frame.label_mask == world.bodies[name])
                assert len(xs) and abs(np.median(xs) - pu) < 15 and xs.min() - 2 <= pu <= xs.max() + 2, name


def test_depth_noise_grows_with_distance_and_drops_edges():
    from breakfast_cli.world.camera import depth_noise

    rng = np.random.default_rng(0)
    near = np.full((120, 160), 0.8)
    far = np.full((120, 160), 2.5)
    e_near = np.std(depth_noise(near, FETCH_HEAD, rng) - near)
    e_far = np.std(depth_noise(far, FETCH_HEAD, rng) - far)
    assert e_far > 3 * e_near
    step = np.full((120, 160), 2.0)
    step[:, 60:100] = 1.0  # a near box in front of a wall
    noisy = depth_noise(step, FETCH_HEAD, rng)
    assert (noisy[:, 100:110] == 0).mean() > 0.5  # projector shadow beside the near surface
    assert (noisy[:, 20:50] == 0).mean() < 0.05
    assert (depth_noise(np.full((10, 10), 5.0), FETCH_HEAD, rng) == 0).all()  # out of range


def test_lighting_varies_with_the_seed():
    with open_world(seed=0) as world:
        t = world.table("kitchen-1")
        pose = head_camera_pose(t.approach, *look_at(t.approach, (*t.center, t.size[2]), 0.2), 0.2)
        a = render_rgbd(world.client, pose, seed=1).rgb.astype(int)
        b = render_rgbd(world.client, pose, seed=1).rgb.astype(int)
        c = render_rgbd(world.client, pose, seed=2).rgb.astype(int)
        assert (a == b).all()
        assert np.abs(a - c).mean() > 2
