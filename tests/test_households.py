"""The two shipped households (tidy, cluttered), the scene schema's yaw and distractors, and
the printed labels' textures."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.household import household_scene_path
from breakfast_cli.house.resources import DEFAULT_SCENE, HOUSEHOLDS
from breakfast_cli.house.scene import load_scene

CATALOG = load_catalog()
TIDY_HEAD = DEFAULT_SCENE.read_text().split("objects:")[0]


def test_household_names_map_to_scene_files():
    assert household_scene_path("tidy") == DEFAULT_SCENE
    assert household_scene_path("cluttered").name == "household_cluttered.yaml"
    with pytest.raises(BreakfastError, match="unknown household 'messy' .*tidy, cluttered"):
        household_scene_path("messy")


def test_both_households_load_and_hold_every_catalog_object():
    tidy = load_scene(household_scene_path("tidy"), CATALOG)
    cluttered = load_scene(household_scene_path("cluttered"), CATALOG)
    assert tidy.distractors == {} and all(p.yaw == 0.0 for p in tidy.objects.values())
    assert set(tidy.objects) == set(cluttered.objects) == set(CATALOG.names)
    assert tidy.tables == cluttered.tables
    assert len(cluttered.distractors) >= 10
    assert not set(cluttered.distractors) & set(CATALOG.names)
    # the look-alikes stand side by side
    for a, b in (("milk", "juice"), ("honey", "jam")):
        pa, pb = cluttered.objects[a], cluttered.objects[b]
        assert pa.table == pb.table and math.dist(pa.at, pb.at) < 0.12, (a, b)
    assert any(abs(p.yaw) > 1.0 for p in cluttered.objects.values())


def _upright(quat) -> float:
    """Tilt of the body's z axis from vertical, degrees."""
    x, y, z, w = quat
    zz = 1 - 2 * (x * x + y * y)
    return math.degrees(math.acos(max(-1.0, min(1.0, zz))))


@pytest.mark.parametrize("household", sorted(HOUSEHOLDS))
def test_every_object_and_distractor_comes_to_rest_on_its_table(household):
    import pybullet as p

    from breakfast_cli.world.world import open_world

    scene = load_scene(household_scene_path(household), CATALOG)
    with open_world(scene, CATALOG, seed=5, settle=0) as world:
        assert set(world.distractors) == set(scene.distractors)
        things = {n: world.bodies[n] for n in scene.objects} | world.distractors
        home = {n: scene.objects[n].table for n in scene.objects} | {
            n: d.table for n, d in scene.distractors.items()}
        # nothing starts inside anything else (a table included)
        solids = list(things.items()) + list(world.table_bodies.items())
        for (a, ba), (b, bb) in itertools.combinations(solids, 2):
            touching = p.getClosestPoints(ba, bb, 0.0, physicsClientId=world.client)
            assert all(c[8] > -0.001 for c in touching), (household, a, b, min(c[8] for c in touching))
        start = {n: world.object_pose(n)[0] for n in things}
        world.step(2.0)
        for name in things:
            pos, quat = world.object_pose(name)
            assert math.dist(pos, start[name]) < 0.005, (household, name, "moved")
            assert _upright(quat) < 3.0, (household, name, "tipped")
            assert world.on_table(name) == home[name], (household, name, pos)


def test_scene_yaw_is_used_and_the_tidy_scene_builds_as_before():
    from breakfast_cli.world.world import open_world

    scene = load_scene(household_scene_path("cluttered"), CATALOG)
    with open_world(scene, CATALOG, seed=0, settle=0) as world:
        _, q = world.object_pose("banana")  # yaw 1.57 in the scene, +- 0.35 of jitter
        yaw = math.atan2(2 * (q[3] * q[2] + q[0] * q[1]), 1 - 2 * (q[1] ** 2 + q[2] ** 2))
        assert abs(abs(yaw) - 1.57) < 0.36 + 1e-6


def _scene(tmp_path, objects="", distractors=""):
    body = TIDY_HEAD + "objects:\n" + (objects or "  milk: {table: kitchen-1, at: [0.0, 0.0]}\n")
    if distractors:
        body += "distractors:\n" + distractors
    path = tmp_path / "scene.yaml"
    path.write_text(body)
    return path


def test_distractor_defaults(tmp_path):
    path = _scene(tmp_path, distractors="  - {name: box_a, table: kitchen-1, at: [0.1, 0.3], shape: box, "
                                         "size: [0.1, 0.1, 0.1], colour: [0.2, 0.2, 0.2]}\n")
    d = load_scene(path, CATALOG).distractors["box_a"]
    assert d.yaw == 0.0 and d.label is None and d.mass == pytest.approx(0.4)
    assert d.as_object().name == "box_a" and not d.as_object().graspable


@pytest.mark.parametrize("objects, distractors, fault", [
    ("  milk: {table: kitchen-1, at: [0, 0], spin: 1}\n", "", "unknown field"),
    ("  milk: {table: kitchen-1, at: [0, 0], yaw: fast}\n", "", "yaw must be a number"),
    ("  milk: {table: kitchen-1, at: [0, 0]}\n  juice: {table: kitchen-1, at: [0.03, 0.0]}\n", "", "overlap"),
    ("  cereal: {table: kitchen-1, at: [0.27, 0.0]}\n", "", "sticks out"),
    ("", "  - {name: milk, table: kitchen-1, at: [0.1, 0.3], shape: box, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0]}\n", "name of another object"),
    ("", "  - {name: vase, table: kitchen-1, at: [0.1, 0.3], shape: blob, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0]}\n", "shape must be one of"),
    ("", "  - {name: vase, table: kitchen-1, at: [0.1, 0.3], shape: box, size: [0.1, 0.1, 0.1]}\n", "missing"),
    ("", "  - {name: vase, table: kitchen-1, at: [0.1, 0.3], shape: box, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0], flavour: 1}\n", "unknown field"),
    ("", "  - {name: vase, table: kitchen-1, at: [0.0, 0.03], shape: box, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0]}\n", "overlap"),
    ("", "  - {name: vase, table: dining, at: [0.18, 0.0], shape: box, size: [0.05, 0.05, 0.1], "
         "colour: [0, 0, 0]}\n", "place slot"),
    ("", "  - {name: ball, table: kitchen-1, at: [0.1, 0.3], shape: sphere, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0], label: {colour: [1, 1, 1]}}\n", "label can be printed on"),
    ("", "  - {name: tin, table: kitchen-1, at: [0.1, 0.3], shape: cylinder, size: [0.1, 0.1, 0.1], "
         "colour: [0, 0, 0], label: {colour: [1, 1, 1], pattern: tartan}}\n", "pattern must be one of"),
])
def test_scene_faults_are_named(tmp_path, objects, distractors, fault):
    with pytest.raises(BreakfastError, match=fault) as err:
        load_scene(_scene(tmp_path, objects, distractors), CATALOG)
    assert str(tmp_path) in str(err.value)


def test_unknown_top_level_key_is_refused(tmp_path):
    path = _scene(tmp_path)
    path.write_text(path.read_text() + "furniture: []\n")
    with pytest.raises(BreakfastError, match="an unknown field; it may hold only distractors, floor_obstacles, objects") as err:
        load_scene(path, CATALOG)
    assert "furniture" not in str(err.value)  # a file's own keys are never printed (issue 35)


# -- printed labels ------------------------------------------------------------------------

def test_label_textures_are_deterministic_and_tell_the_look_alikes_apart(tmp_path, monkeypatch):
    from breakfast_cli.world.textures import texture_file, texture_image

    monkeypatch.setenv("BREAKFAST_CACHE", str(tmp_path))
    milk, juice, honey, jam = (CATALOG.get(n) for n in ("milk", "juice", "honey", "jam"))
    assert milk.size == juice.size and honey.size == jam.size  # same carton, same jar
    assert max(abs(a - b) for a, b in zip(milk.colour, juice.colour)) < 0.1
    a = texture_image(milk)
    assert np.array_equal(a, texture_image(milk))
    path = texture_file(milk)
    assert path.is_file() and path.parent == tmp_path / "textures"
    assert texture_file(milk) == path  # cached
    for x, y in ((milk, juice), (honey, jam)):
        diff = np.abs(texture_image(x).astype(int) - texture_image(y).astype(int)).sum(axis=2)
        assert (diff > 60).mean() > 0.1, (x.name, y.name)  # their labels differ in print
    with pytest.raises(ValueError):
        texture_image(CATALOG.get("apple"))  # unlabelled


def test_the_renderer_shows_the_label(tmp_path, monkeypatch):
    """A labelled carton's pixels carry its band colour; an unlabelled catalog copy of it is flat."""
    from dataclasses import replace

    from breakfast_cli.body.camera import CameraPose
    from breakfast_cli.house.catalog import Catalog
    from breakfast_cli.world.camera import NEUTRAL_LIGHT, render_rgbd
    from breakfast_cli.world.world import open_world

    monkeypatch.setenv("BREAKFAST_CACHE", str(tmp_path))
    milk = CATALOG.get("milk")
    for labelled in (True, False):
        obj = milk if labelled else replace(milk, label=None)
        cat = Catalog((obj,))
        scene = load_scene(_scene(tmp_path), cat)
        with open_world(scene, cat, seed=0, settle=0) as world:
            (x, y, z), _ = world.object_pose("milk")
            eye = np.array([x - 0.4, y, z + 0.05])
            pose = CameraPose.from_eye_forward_up(eye, np.array([x, y, z]) - eye, (0, 0, 1))
            frame = render_rgbd(world.client, pose, noise=False, lighting=NEUTRAL_LIGHT, labels=True)
            pix = frame.rgb[frame.label_mask == world.bodies["milk"]].astype(int)
        blue = (pix[:, 2] - pix[:, 0] > 60).mean()
        if labelled:
            assert blue > 0.15, blue  # the blue band seen on the carton
        else:
            assert blue < 0.01, blue
