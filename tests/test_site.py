"""A site: what a Fetch owner gives the robot (a map_server map and tables marked by a person).

The shipped sites are what the survey makes of the shipped households (so they cannot go
stale); a site directory round-trips; bad site files are one-line errors naming the file;
the marks carry the stated error; the mind's house comes from the site alone (no object
positions); and the robot's own depth corrects a badly marked table's height and near edge.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.site import load_site, parse_site, site_files, write_site

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("household", ["tidy", "cluttered"])
def test_shipped_sites_are_the_surveys_of_the_households(household):
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import households
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.world.survey import survey_files

    scene = load_scene(households()[household], catalog=load_catalog())
    shipped = load_site(ROOT / "sim_scenes" / "sites" / household)
    surveyed = parse_site(survey_files(scene), "survey")
    assert shipped.tables == surveyed.tables and shipped.dock == surveyed.dock
    assert np.array_equal(shipped.image, surveyed.image)
    assert shipped.resolution == 0.05 and shipped.map_source == "floor plan"
    assert (ROOT / "sim_scenes" / "sites" / "README.md").read_text().count("floor plan") >= 1


def test_a_scene_files_marks_follow_its_contents_not_where_it_lies(tmp_path):
    """The same household file in two directories (two tests' tmp dirs, two machines) is marked the
    same, so a seed means the same setup there; another household is marked otherwise."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import households
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.world.survey import survey_site

    text = households()["tidy"].read_text()
    sites = []
    for where, body in (("a", text), ("b/c", text), ("d", text.replace("honey:", "honey: ", 1) + "\n# moved\n")):
        path = tmp_path / where / "mine.yaml"
        path.parent.mkdir(parents=True)
        path.write_text(body)
        sites.append(survey_site(load_scene(path, catalog=load_catalog())))
    assert sites[0].tables == sites[1].tables and sites[0].dock == sites[1].dock
    assert sites[2].tables != sites[0].tables


def test_marks_are_off_by_a_persons_error_and_hold_no_positions():
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.world.survey import CENTRE_SIGMA, site_error

    scene = load_scene()
    site = load_site(ROOT / "sim_scenes" / "sites" / "tidy")
    err = site_error(site, scene)
    assert 0.0 < err["tables_centre_error_m"]["mean"] < 4 * CENTRE_SIGMA
    assert err["tables_height_error_m"]["max"] > 0.0
    house = site.mind_scene()
    assert set(house.tables) == set(scene.tables) and set(house.objects) == set(scene.objects)
    assert all(p.at == (0.0, 0.0) for p in house.objects.values())  # where things are is the robot's to find
    assert house.room == pytest.approx(scene.room, abs=0.051)
    occ, origin, res = site.occupancy()
    assert occ.shape == (int(round((origin[0] * -2) / res)), int(round((origin[1] * -2) / res)))


def test_a_site_round_trips_through_its_directory(tmp_path):
    site = load_site(ROOT / "sim_scenes" / "sites" / "cluttered")
    write_site(site, tmp_path / "mine")
    again = load_site(tmp_path / "mine")
    assert again.tables == site.tables and np.array_equal(again.image, site.image)
    assert sorted(p.name for p in (tmp_path / "mine").iterdir()) == ["map.pgm", "map.yaml", "tables.yaml"]


def _files():
    return site_files(load_site(ROOT / "sim_scenes" / "sites" / "tidy"))


@pytest.mark.parametrize("change, fault", [
    (lambda f: f.update({"map.pgm": b"P2\n1 1\n255\n0"}), "not a binary PGM"),
    (lambda f: f.update({"map.pgm": f["map.pgm"][:-10]}), "cut short"),
    (lambda f: f.update({"map.yaml": b"image: map.pgm\norigin: [0, 0, 0]\n"}), "needs image, resolution and origin"),
    (lambda f: f.update({"map.yaml": f["map.yaml"].replace(b"resolution: 0.05", b"resolution: 5")}), "resolution"),
    (lambda f: f.update({"tables.yaml": b"tables: []\n"}), "non-empty list"),
    (lambda f: f.update({"tables.yaml": f["tables.yaml"].replace(b"role: dining", b"role: kitchen")}),
     "exactly one table"),
])
def test_bad_site_files_are_one_line_errors(change, fault):
    files = _files()
    change(files)
    with pytest.raises(BreakfastError, match=fault) as e:
        parse_site(files, "owner-site")
    assert "\n" not in str(e.value)


def test_a_missing_site_directory_is_one_line(tmp_path):
    with pytest.raises(BreakfastError, match="no such site directory"):
        load_site(tmp_path / "nowhere")


@pytest.mark.slow
def test_the_robot_measures_a_badly_marked_table():
    """The kitchen table marked 5 cm too near the robot and 3 cm too high: one look and the
    robot has its top within 5 mm and its near edge within 1.5 cm of the truth."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.robot.table_survey import measure_table
    from breakfast_cli.sessions.episode import robot_in
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    true = scene.tables["kitchen-1"]
    with open_world(scene, catalog, seed=0) as world, robot_in(world, "realistic", seed=0,
                                                                start=true.approach) as (_, _, _, mind):
        mind.step(0.5)
        marked = dataclasses.replace(true, center=(true.center[0] - 0.05, true.center[1]),
                                     size=(true.size[0], true.size[1], true.size[2] + 0.03))
        mind.look_at((marked.center[0], marked.center[1], marked.size[2]))
        table, facts = measure_table(mind.frame("qvga"), marked, mind.base_pose()[:2])
    assert table is not None, facts
    assert abs(table.size[2] - true.size[2]) < 0.005
    near_true = true.center[0] - true.size[0] / 2
    near_measured = table.center[0] - table.size[0] / 2
    assert abs(near_measured - near_true) < 0.015, facts
    assert abs(math.degrees(table.yaw - true.yaw)) < 1.5
