"""Every robot's shards merge, and a merge accepts only values a setup produces (issue 35):
--robot ideal shards failed on their null robot_seed; views -3, contacts.moved -5,
timing.cpu_seconds -1, mistaken_for "../../etc/passwd" and grasp.axis "../x" were accepted.
Keys a newer robot adds beside them stay accepted, as small plain data."""

from __future__ import annotations

import copy
import json

import pytest

PRESET = """schema_version: 1
breakfasts:
  - {name: fruit, items: [apple, banana]}
"""


@pytest.fixture(scope="module", params=["realistic", "ideal"])
def shard(request, tmp_path_factory):
    """A real one-setup shard of each robot (an apple really picked: views and a grasp)."""
    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    d = tmp_path_factory.mktemp(f"shard-{request.param}")
    (d / "preset.yaml").write_text(PRESET)
    out = d / "s.json"
    res = CliRunner().invoke(app, ["simulate-days", "--sim", "--robot", request.param, "--days", "1", "--seeds", "0",
                                   "--preset", str(d / "preset.yaml"), "--shard", "1/1", "--out", str(out)],
                             env={"BREAKFAST_HOME": str(d / "home")})
    assert res.exit_code == 0, res.stderr
    return request.param, json.loads(out.read_text())


def _merge(run, tmp_path, doc, code):
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    out = tmp_path / "report"
    result = run("reproduce", "merge", path, "--out", out, code=code)
    return result, out


def test_each_robots_shard_merges(run, tmp_path, shard):
    kind, doc = shard
    robot = next(iter(doc["results"].values()))["outcome"]["robot"]
    assert robot["kind"] == kind and (robot["robot_seed"] is None) == (kind == "ideal")
    _, out = _merge(run, tmp_path, doc, 0)
    assert json.loads((out / "results.json").read_text())


def _picked(doc):
    """The first result and an object the robot itself picked (with views and a grasp)."""
    for key in sorted(doc["results"]):
        outcome = doc["results"][key]["outcome"]
        for obj in outcome["objects"]:
            if obj.get("grasp"):
                return outcome, obj
    raise AssertionError("no object was picked by the robot")


HOSTILE = [
    ("object", "views", -3), ("object", "views", 99_999_999), ("object", "views", 1.5), ("object", "views", "3"),
    ("object", "mistaken_for", "../../etc/passwd"), ("object", "mistaken_for", "Milk"), ("object", "mistaken_for", 5),
    ("object", "item", "../x"), ("grasp", "axis", "../x"), ("grasp", "approach", "/tmp/y"), ("grasp", "axis", 7),
    ("grasp", "approach", None),
    ("contacts", "moved", -5), ("contacts", "knocked_over", 10**12), ("contacts", "distractors", None),
    ("timing", "cpu_seconds", -1), ("timing", "wall_seconds", 1e300), ("timing", "cpu_seconds", "fast"),
    ("robot", "robot_seed", -1), ("robot", "robot_seed", "0"),
]


@pytest.mark.parametrize("where, key, value", HOSTILE, ids=lambda v: str(v)[:20])
def test_a_value_no_setup_produces_is_refused(run, tmp_path, shard, where, key, value):
    _, doc = shard
    doc = copy.deepcopy(doc)
    outcome, obj = _picked(doc)
    node = {"object": obj, "grasp": obj.get("grasp"), "robot": outcome["robot"]}.get(where, outcome.get(where))
    node[key] = value
    result, out = _merge(run, tmp_path, doc, 2)
    assert key in result.stderr and not out.exists()


def test_keys_a_newer_robot_adds_stay_accepted(run, tmp_path, shard):
    """Open-set perception adds per-object keys (believed_delivered, ...): kept, as plain data."""
    _, doc = shard
    doc = copy.deepcopy(doc)
    outcome, obj = _picked(doc)
    obj["believed_delivered"] = True
    obj["grasp"]["width_m"] = 0.07
    outcome["contacts"]["pushed"] = 2
    outcome["timing"]["planning_seconds"] = 0.5
    outcome["robot"]["lidar"] = "sick"
    _merge(run, tmp_path, doc, 0)
