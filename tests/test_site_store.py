"""The store keeps the robot's site per household: a new store gets the household's shipped
site on its first write; `site import DIR` makes an owner's own its site (checked whole first,
the store left as it was when it is bad); `site show` says which site the robot uses and where
it came from; --sim runs and `serve --ros` start from it."""

from __future__ import annotations

import shutil
from pathlib import Path

from conftest import snapshot

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ROOT / "sim_scenes" / "sites"


def test_a_new_store_gets_the_households_shipped_site_on_its_first_write(run, home):
    before = run.json("site", "show")
    assert before["from"] == "shipped" and Path(before["site"]) == SHIPPED / "tidy"
    assert not home.exists() or not (home / "sites").exists()  # showing writes nothing
    run("teach", "quick", "--items", "milk")
    for name in ("map.yaml", "map.pgm", "tables.yaml"):
        assert (home / "sites" / "tidy" / name).read_bytes() == (SHIPPED / "tidy" / name).read_bytes()
    doc = run.json("site", "show")
    assert doc["from"] == "store" and Path(doc["site"]) == home / "sites" / "tidy"
    assert doc["map"]["source"] == "floor plan" and doc["map"]["resolution_m"] == 0.05
    assert [t["role"] for t in doc["tables"]].count("dining") == 1


def test_site_import_takes_an_owners_site_and_the_robot_starts_from_it(run, home, tmp_path):
    run("teach", "quick", "--items", "milk")
    mine = tmp_path / "mine"
    shutil.copytree(SHIPPED / "tidy", mine)
    text = (mine / "map.yaml").read_text().replace("source: floor plan", "source: gmapping")
    (mine / "map.yaml").write_text(text)
    doc = run.json("site", "import", mine)
    assert doc["from"] == "store" and doc["map"]["source"] == "gmapping"
    assert (home / "sites" / "tidy" / "map.yaml").read_text() == text
    from breakfast_cli.sessions.app_state import AppState

    assert AppState(home).site().map_source == "gmapping"  # what every --sim run and serve --ros start from


def test_a_bad_site_is_one_line_and_leaves_the_store_as_it_was(run, home, tmp_path):
    run("teach", "quick", "--items", "milk")
    bad = tmp_path / "bad"
    shutil.copytree(SHIPPED / "tidy", bad)
    (bad / "tables.yaml").write_text("tables: []\n")
    before = snapshot(home)
    result = run("site", "import", bad, code=2)
    assert "tables.yaml" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert snapshot(home) == before
