import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.scene import load_scene
from breakfast_cli.planning.planner import plan


@pytest.fixture(scope="module")
def world():
    cat = load_catalog()
    return cat, load_scene(catalog=cat)


def test_scene_places_every_catalog_object(world):
    cat, scene = world
    assert set(scene.objects) == set(cat.names)
    assert {t.role for t in scene.tables.values()} == {"kitchen", "dining"}
    assert sum(t.role == "kitchen" for t in scene.tables.values()) == 3


def test_each_graspable_object_is_fetched_and_placed(world):
    cat, scene = world
    steps = plan(["milk", "cereal", "bowl", "spoon"], cat, scene)
    picks = [s.object for s in steps if s.action == "pick"]
    assert sorted(picks) == ["cereal", "milk"]
    for item in picks:
        i = next(k for k, s in enumerate(steps) if s.action == "pick" and s.object == item)
        assert steps[i - 2].action == "navigate" and steps[i - 2].table == scene.table_of(item).name
        assert steps[i - 1].action == "look"
        assert steps[i + 1].action == "navigate" and steps[i + 1].table == "dining"
        assert steps[i + 2].action == "place" and steps[i + 2].object == item
    asks = sorted(s.object for s in steps if s.action == "ask_user")
    assert asks == ["bowl", "spoon"]
    slots = [s.slot for s in steps if s.slot is not None]
    assert sorted(slots) == list(range(4))  # every object its own slot


def test_too_many_objects_for_the_slots(world):
    cat, scene = world
    with pytest.raises(BreakfastError, match="slots"):
        plan(cat.names, cat, scene)


def test_scene_file_errors_are_located(tmp_path):
    cat = load_catalog()
    bad = tmp_path / "scene.yaml"
    bad.write_text("room: {size: [8, 6]}\ntables:\n  - {name: k, role: kitchen, center: [0, 0], size: [1, 1, 0.7], approach: [0, 0, 0]}\nobjects: {}\n")
    with pytest.raises(BreakfastError, match="dining"):
        load_scene(bad, cat)
    bad.write_text(
        "room: {size: [8, 6]}\ntables:\n"
        "  - {name: k, role: kitchen, center: [0, 0], size: [1, 1, 0.7], approach: [0, 0, 0]}\n"
        "  - {name: d, role: dining, center: [3, 0], size: [1, 1, 0.7], approach: [2, 0, 0], slots: [[0, 0]]}\n"
        "objects: {milk: {table: nowhere, at: [0, 0]}}\n"
    )
    with pytest.raises(BreakfastError, match="milk"):
        load_scene(bad, cat)


def test_serve_with_object_the_scene_lacks(run, taught, tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text(
        "room: {size: [8, 6]}\ntables:\n"
        "  - {name: k, role: kitchen, center: [0, 0], size: [1, 1, 0.7], approach: [0, 0, 0]}\n"
        "  - {name: d, role: dining, center: [3, 0], size: [1, 1, 0.7], approach: [2, 0, 0], slots: [[0, 0], [0.2, 0]]}\n"
        "objects: {milk: {table: k, at: [0, 0]}}\n"
    )
    result = run("--scene", scene, "serve", "milk-in-a-cup", code=2)
    assert "cup" in result.stderr
    assert run.json("stm", "show")["window"] == []  # nothing logged
