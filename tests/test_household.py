"""The store remembers its household (issue 8, items 3 and 4): catalog, scene and perception
model; environment variables; mismatch errors; the README walk-through, end to end; and
simulate-days on a store that already holds breakfasts."""

import json
import re
import shlex
from pathlib import Path

import pytest

from breakfast_cli.resources import ROOT
from conftest import snapshot

EXAMPLES = ROOT / "docs" / "examples"
CATALOG = EXAMPLES / "my-catalog.yaml"
SCENE = EXAMPLES / "my-house.yaml"


@pytest.fixture
def mine(run, home):
    """A store taught with the example catalog and scene."""
    run("--catalog", CATALOG, "--scene", SCENE, "teach", "rice-and-miso", "--items", "rice,miso,chopsticks")
    return home


def test_the_store_remembers_its_catalog_and_scene(run, mine, tmp_path):
    record = json.loads((mine / "household.json").read_text())
    assert record["catalog"]["copy"] == "catalog.yaml" and record["scene"]["copy"] == "scene.yaml"
    assert (mine / "catalog.yaml").read_bytes() == CATALOG.read_bytes()
    # later commands without --catalog: the store's (before, `unknown object 'rice'`)
    run("teach", "matcha-time", "--items", "matcha,mug")
    assert [b["name"] for b in run.json("memory", "list")] == ["rice-and-miso", "matcha-time"]
    plan = run.json("serve", "rice-and-miso")["plan"]
    assert {s.get("table") for s in plan} == {"counter", "dining"}  # the store's scene, not the shipped one
    doc = run.json("household", "show")
    assert doc["catalog"]["objects"] == 5 and doc["scene"]["chosen_by"] == "store"
    assert doc["catalog"]["recorded_from"] == str(CATALOG)


def test_a_different_catalog_is_a_clear_error(run, mine, monkeypatch):
    before = snapshot(mine)
    err = run("--catalog", ROOT / "data" / "objects.yaml", "memory", "list", code=2).stderr
    assert "belongs to the catalog" in err and "lacks rice" in err and "household update" in err
    monkeypatch.setenv("BREAKFAST_CATALOG", str(ROOT / "data" / "objects.yaml"))
    assert "$BREAKFAST_CATALOG" in run("memory", "list", code=2).stderr
    monkeypatch.setenv("BREAKFAST_CATALOG", str(CATALOG))  # the same objects: fine
    assert len(run.json("memory", "list")) == 1
    assert snapshot(mine) == before


def test_household_update_records_a_compatible_catalog(run, mine, tmp_path):
    bigger = tmp_path / "bigger.yaml"
    bigger.write_text(CATALOG.read_text() + "  - {name: natto, kind: food, graspable: true, shape: box, "
                      "size: [0.06, 0.06, 0.04], colour: [0.9, 0.8, 0.5], mass: 0.05}\n")
    assert "differs (adds natto)" in run("--catalog", bigger, "memory", "list", code=2).stderr
    run("--catalog", bigger, "household", "update")
    assert run.json("household", "show")["catalog"]["objects"] == 6
    run("teach", "natto-rice", "--items", "rice,natto")
    shipped = ROOT / "data" / "objects.yaml"
    before = snapshot(mine)
    assert "do not read under" in run("--catalog", shipped, "household", "update", code=2).stderr
    assert snapshot(mine) == before


def test_an_explicit_scene_is_told_otherwise_not_a_mismatch(run, mine, tmp_path, monkeypatch):
    moved = tmp_path / "moved.yaml"
    moved.write_text(SCENE.read_text().replace("counter", "sideboard"))
    plan = run.json("--scene", moved, "serve", "rice-and-miso")["plan"]
    assert "sideboard" in {s.get("table") for s in plan}
    monkeypatch.setenv("BREAKFAST_SCENE", str(moved))
    assert "sideboard" in {s.get("table") for s in run.json("serve", "rice-and-miso")["plan"]}
    lacking = tmp_path / "lacking.yaml"
    lacking.write_text(re.sub(r"\n  miso: .*", "", SCENE.read_text()))
    before = snapshot(mine)
    err = run("--scene", lacking, "serve", "rice-and-miso", code=2).stderr
    assert "has no miso on any table" in err and "--scene FILE" in err
    assert snapshot(mine) == before


def test_custom_catalog_with_the_shipped_scene_says_what_to_do(run, home):
    run("--catalog", CATALOG, "teach", "rice-and-miso", "--items", "rice,miso")
    before = snapshot(home)
    err = run("serve", "rice-and-miso", code=2).stderr
    assert "the shipped scene" in err and "has no rice, miso" in err and "--scene FILE" in err
    assert snapshot(home) == before


def test_a_store_from_before_records_gets_a_hint(run, home):
    home.mkdir(parents=True)
    (home / "memory.yaml").write_text("schema_version: 1\nbreakfasts:\n  - {name: r, items: [rice, miso]}\n")
    assert "taught with --catalog FILE" in run("memory", "list", code=2).stderr
    run("--catalog", CATALOG, "--scene", SCENE, "teach", "m", "--items", "matcha")  # records it now
    assert len(run.json("memory", "list")) == 2


def test_the_sim_commands_say_what_to_train(run, mine):
    before = snapshot(mine)
    err = run("serve", "rice-and-miso", "--sim", code=2).stderr
    assert "was not trained on rice" in err and f"breakfast --home {mine} perception train" in err
    assert "perception train" in run("teach", "x", "--sim-place", "rice", code=2).stderr
    assert snapshot(mine) == before


def test_training_never_overwrites_the_shipped_model(run, mine):
    err = run("perception", "train", "--images", "1", "--model-dir", ROOT / "data" / "perception", code=2).stderr
    assert "holds the shipped model" in err


def _walkthrough() -> list[str]:
    guide = (ROOT / "docs" / "store.md").read_text()
    section = guide.split("## Your own household", 1)[1].split("\n## ", 1)[0]
    return [line.strip() for line in section.splitlines() if line.startswith("    breakfast ")]


@pytest.mark.slow
def test_readme_walkthrough_end_to_end(run, home, monkeypatch):
    """Every `breakfast` line of docs/store.md's 'Your own household', as written, from the repo root."""
    monkeypatch.chdir(ROOT)
    lines = _walkthrough()
    assert len(lines) >= 6 and any("--sim" in line for line in lines)
    for line in lines:
        command, _, comment = line.partition("#")
        args = shlex.split(command)[1:]
        expect_error = comment.strip().startswith("error")
        if "--sim" in args and not expect_error:
            doc = run.json(*args)  # --json changes only the printing
            assert {o["item"] for o in doc["objects"]} == {"rice", "miso", "chopsticks"}
            assert all(o["delivered"] for o in doc["objects"] if not o["user_fetch"]), doc["objects"]
        else:
            run(*args, code=2 if expect_error else 0)
    assert (home / "perception" / "model.json").is_file()
    assert json.loads((home / "perception" / "model.json").read_text())["classes"][:5] == \
        ["rice", "miso", "matcha", "mug", "chopsticks"]


# simulate-days --home on a store that holds breakfasts (issue 8, item 4)

def test_simulate_days_runs_on_a_copy_of_home(run, taught):
    run("serve", "fruit-plate")
    before = snapshot(taught)
    doc = run.json("--home", taught, "simulate-days", "--days", "6")
    assert doc["store"] == {"mode": "copy", "home": str(taught)}
    assert doc["days"][0]["day"] == 2  # it continues the store's log ...
    assert snapshot(taught) == before  # ... on a copy
    assert "ran on a copy" in run("--home", taught, "simulate-days", "--days", "2").stdout


def test_simulate_days_in_place_appends(run, taught):
    run.json("--home", taught, "simulate-days", "--days", "3", "--in-place")
    assert run.json("stm", "show")["next_day"] == 4


@pytest.mark.parametrize("args, message", [
    (["simulate-days", "--preset", "large-20"], "would mix them"),
    (["simulate-days", "--preset", "paper-7", "--in-place"], "would mix them"),
    (["simulate-days", "--sim", "--in-place"], "--in-place is for the symbolic protocol"),
    (["simulate-days", "--sim", "--preset", "paper-7"], "would mix them"),
])
def test_simulate_days_refuses_the_mix(run, taught, args, message):
    before = snapshot(taught)
    assert message in run("--home", taught, *args, code=2).stderr
    assert snapshot(taught) == before


def test_in_place_needs_home(run, no_home):
    assert "--in-place needs --home or $BREAKFAST_HOME" in run("simulate-days", "--in-place", code=2).stderr
    assert not no_home.exists()


def test_scene_resolution_is_one_function_with_household_choices(tmp_path, monkeypatch):
    """resolve_scene_path(store, record, --scene, --household): the order --scene > --household >
    $BREAKFAST_SCENE > the store's > shipped; --household NAME picks a shipped scene file."""
    from breakfast_cli.errors import BreakfastError
    from breakfast_cli.household import resolve_scene_path
    from breakfast_cli.resources import DEFAULT_SCENE
    from breakfast_cli.store import Store

    store = Store(tmp_path / "h")
    record = {"scene": {"path": "/elsewhere/mine.yaml", "copy": "scene.yaml"}}
    assert resolve_scene_path(store, None, None, None).how == "shipped"
    assert resolve_scene_path(store, record, None, None).path == store.path("scene.yaml")
    monkeypatch.setenv("BREAKFAST_SCENE", str(SCENE))
    assert resolve_scene_path(store, record, None, None).how == "$BREAKFAST_SCENE"
    tidy = resolve_scene_path(store, record, None, "tidy")
    assert (tidy.path, tidy.how, tidy.explicit) == (DEFAULT_SCENE, "--household", True)
    assert resolve_scene_path(store, record, SCENE, None).how == "--scene"
    with pytest.raises(BreakfastError, match="not both"):
        resolve_scene_path(store, record, SCENE, "tidy")
    with pytest.raises(BreakfastError, match="unknown household 'tidyy' \\(choices: tidy, cluttered\\) \\(did you mean 'tidy'"):
        resolve_scene_path(store, record, None, "tidyy")
