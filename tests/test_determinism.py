"""Same seed, same outcome: two runs of one setup give the same JSON, timings (wall and CPU) aside."""

from __future__ import annotations

import json

import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped


@pytest.mark.slow
@pytest.mark.parametrize("robot", ["realistic", "ideal"])
def test_the_same_seed_gives_byte_identical_json(robot):
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    docs, logs = [], []
    for _ in range(2):
        r = run_setup(["cup", "spoon"], seed=11, catalog=catalog, scene=scene, detect=detect, robot=robot)
        doc = r.to_json()
        assert doc.pop("wall_seconds") > 0
        timing = doc.pop("timing")  # the compute it took, in CPU seconds: a timing like the wall's
        # the compute, and with the world in its driver process its split and the port's round trips
        assert timing["cpu_seconds"] > 0 and set(timing) == {"wall_seconds", "cpu_seconds", "world_cpu_seconds",
                                                             "mind_cpu_seconds", "round_trips", "port_cpu_seconds"}
        docs.append(json.dumps(doc, sort_keys=True))
        logs.append(list(r.log))
    assert docs[0] == docs[1]
    assert logs[0] == logs[1]  # the robot's own account too, step by step
    assert json.loads(docs[0])["sim_seconds"] > 10
