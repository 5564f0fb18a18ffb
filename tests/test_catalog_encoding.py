import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.memory.encoding import decode, encode, encode_many, food_context, from_food_context

PAPER_OBJECTS = ["milk", "cup", "cereal", "bowl", "spoon", "apple", "orange", "honey", "banana"]


def test_shipped_catalog_has_25_objects_with_the_papers_nine():
    cat = load_catalog()
    assert len(cat) == 25
    assert set(PAPER_OBJECTS) <= set(cat.names)
    for name in ("banana", "bowl", "spoon"):  # the paper's Fetch could not grasp these
        assert not cat.get(name).graspable
    for name in ("milk", "cup", "cereal", "apple", "orange", "honey"):
        assert cat.get(name).graspable
    assert cat.get("bowl").kind == "utensil" and cat.get("honey").kind == "food"


def test_encode_decode_round_trip_in_catalog_order():
    cat = load_catalog()
    lv = encode(["spoon", "milk", "bowl", "cereal"], cat)
    assert lv.shape == (25,) and lv.sum() == 4
    assert decode(lv, cat) == ("milk", "cereal", "bowl", "spoon")
    ctx = food_context(lv, cat)
    assert ctx.food.sum() == 2 and ctx.utensil.sum() == 2
    assert len(ctx.food) == len(cat.foods) and len(ctx.utensil) == len(cat.utensils)
    assert np.array_equal(from_food_context(ctx, cat), lv)


def test_every_subset_round_trips():
    cat = load_catalog()
    rng = np.random.default_rng(0)
    rows = rng.random((200, len(cat))) < 0.3
    sets = [tuple(n for n, keep in zip(cat.names, row) if keep) for row in rows]
    lvs = encode_many(sets, cat)
    for items, lv in zip(sets, lvs):
        assert decode(lv, cat) == items


def test_decode_rejects_non_binary_and_wrong_length():
    cat = load_catalog()
    with pytest.raises(BreakfastError):
        decode(np.full(25, 0.4), cat)
    with pytest.raises(BreakfastError):
        decode(np.zeros(3), cat)


def write(tmp_path, text):
    p = tmp_path / "cat.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "body, fault",
    [
        ("objects: []", "non-empty"),
        ("objects:\n  - {name: milk, kind: drink, graspable: true, shape: box, size: [1,1,1], colour: [1,1,1], mass: 1}", "kind"),
        ("objects:\n  - {name: milk, kind: food, graspable: yes please, shape: box, size: [1,1,1], colour: [1,1,1], mass: 1}", "graspable"),
        ("objects:\n  - {name: milk, kind: food, graspable: true, shape: blob, size: [1,1,1], colour: [1,1,1], mass: 1}", "shape"),
        ("objects:\n  - {name: milk, kind: food, graspable: true, shape: box, size: [1,1], colour: [1,1,1], mass: 1}", "size"),
        ("objects:\n  - {name: milk, kind: food, graspable: true, shape: box, size: [1,1,1], colour: [2,1,1], mass: 1}", "colour"),
        ("objects:\n  - {name: milk, kind: food, graspable: true, shape: box, size: [1,1,1], colour: [1,1,1]}", "missing"),
        ("objects:\n  - {name: milk, kind: food, graspable: true, shape: box, size: [1,1,1], colour: [1,1,1], mass: 1, x: 2}", "unknown field"),
        ("objects:\n  - {name: Milk!, kind: food, graspable: true, shape: box, size: [1,1,1], colour: [1,1,1], mass: 1}", "name"),
        ("objects: [", "not valid YAML"),
        ("schema_version: 9\nobjects: []", "newer"),
    ],
)
def test_catalog_validation_names_the_fault(tmp_path, body, fault):
    with pytest.raises(BreakfastError, match=fault) as err:
        load_catalog(write(tmp_path, body))
    assert str(tmp_path) in str(err.value)


def test_user_catalog_via_cli(run, tmp_path):
    p = write(
        tmp_path,
        "objects:\n"
        "  - {name: porridge, kind: food, graspable: true, shape: cylinder, size: [0.1,0.1,0.1], colour: [1,1,1], mass: 0.3}\n"
        "  - {name: bowl, kind: utensil, graspable: true, shape: hollow_cylinder, size: [0.15,0.15,0.06], colour: [0,0,1], mass: 0.2}\n",
    )
    run("--catalog", p, "teach", "oats", "--items", "porridge,bowl")
    assert run.json("--catalog", p, "memory", "list") == [{"name": "oats", "items": ["porridge", "bowl"], "origin": "taught"}]
