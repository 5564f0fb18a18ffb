"""reproduce merge treats shards as untrusted input: every tampered field is one line naming the
shard and the field, exit 2, and nothing is written (no --out, no staging directory, no picture
anywhere else); a good merge builds its output beside --out and moves it into place."""

from __future__ import annotations

import base64
import copy
import json
import os

import pytest

FETCH_ONLY = """schema_version: 1
breakfasts:
  - {name: banana, items: [banana]}
  - {name: banana-bowl, items: [banana, bowl]}
"""
PNG = base64.b64encode(b"\x89PNG\r\n\x1a\n" + bytes(32)).decode()


@pytest.fixture(scope="module")
def shard_doc(tmp_path_factory):
    """A real shard of a two-seed, two-day protocol of user-fetched breakfasts (seconds to run)."""
    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    d = tmp_path_factory.mktemp("shard")
    preset = d / "fetch.yaml"
    preset.write_text(FETCH_ONLY)
    out = d / "s.json"
    env = {"BREAKFAST_HOME": str(d / "home")}
    res = CliRunner().invoke(app, ["simulate-days", "--sim", "--days", "2", "--seeds", "0..1", "--preset", str(preset),
                                   "--shard", "1/1", "--out", str(out)], env=env)
    assert res.exit_code == 0, res.stderr
    return json.loads(out.read_text())


def first(doc):
    return doc["results"]["setup/0/1"]


def _set(path, value):
    def edit(doc):
        node = doc
        for k in path[:-1]:
            node = node[k]
        node[path[-1]] = value
    return edit


def _outcome(key, value):
    return lambda doc: first(doc)["outcome"].__setitem__(key, value)


def _object(key, value):
    return lambda doc: first(doc)["outcome"]["objects"][0].__setitem__(key, value)


def _captures(caps):
    return lambda doc: first(doc).__setitem__("captures", caps)


def _dup_task(doc):
    doc["tasks"][1] = doc["tasks"][0]


def _drop_result(doc):
    del doc["results"]["setup/0/2"]


TAMPERED = [
    ("sim_seconds string", _outcome("sim_seconds", "x"), "outcome.sim_seconds"),
    ("sim_seconds negative", _outcome("sim_seconds", -1), "outcome.sim_seconds"),
    ("sim_seconds huge", _outcome("sim_seconds", 1e300), "outcome.sim_seconds"),
    ("wall_seconds missing", lambda d: first(d)["outcome"].pop("wall_seconds"), "lacks 'wall_seconds'"),
    ("outcome null", lambda d: first(d).__setitem__("outcome", None), "outcome: must be a mapping"),
    ("correct yes", _outcome("correct", "yes"), "outcome.correct"),
    ("objects not a list", _outcome("objects", {}), "outcome.objects"),
    ("pe seven", _object("pe", 7), "objects[0].pe"),
    ("attempts negative", _object("attempts", -3), "objects[0].attempts"),
    ("pose error string", _object("pose_error_m", "far"), "objects[0].pose_error_m"),
    ("item not asked", _object("item", "milk"), "not the task's"),
    ("robot kind", lambda d: first(d)["outcome"]["robot"].__setitem__("kind", "android"), "robot.kind"),
    ("robot loc", lambda d: first(d)["outcome"]["robot"].__setitem__("localisation_error_m", 3), "localisation_error_m"),
    ("bad base64", _captures({"dining-final.png": "!!!not base64"}), "not valid base64"),
    ("not a png", _captures({"dining-final.png": base64.b64encode(b"hello").decode()}), "not a PNG"),
    ("capture escapes", _captures({"../../../../x.png": PNG}), "not a plain file name"),
    ("capture absolute", _captures({"/tmp/elsewhere.png": PNG}), "not a plain file name"),
    ("capture txt", _captures({"elsewhere.txt": PNG}), "not a plain file name"),
    ("capture hidden", _captures({".x.png": PNG}), "not a plain file name"),
    ("capture not text", _captures({"dining-final.png": 5}), "base64 text"),
    ("stm_every zero", _set(["config", "stm_every"], 0), "config.stm_every"),
    ("days a million", _set(["config", "days"], 1_000_000), "config.days"),
    ("seeds 100000", _set(["config", "seeds"], list(range(100_000))), "config.seeds"),
    ("seed twice", _set(["config", "seeds"], [0, 0]), "seed 0 is listed twice"),
    ("seed negative", _set(["config", "seeds"], [-1, 1]), "config.seeds[0]"),
    ("no breakfasts", _set(["config", "breakfasts"], []), "config.breakfasts"),
    ("breakfast twice", _set(["config", "breakfasts"], [{"name": "b", "items": ["banana"]}] * 2), "appears twice"),
    ("unknown config key", _set(["config", "extra"], 1), "unknown key 'extra'"),
    ("command", _set(["config", "command"], "rm -rf"), "config.command"),
    ("robot option", _set(["config", "setup_options", "robot"], 3), "setup_options.robot"),
    ("surprise count", _set(["config", "surprise_count"], 10**9), "config.surprise_count"),
    ("task twice", _dup_task, "listed twice"),
    ("result missing", _drop_result, "setup/0/2"),
    ("task key junk", _set(["tasks", 0], "../x/1"), "not a task key"),
    ("task seed unknown", lambda d: (d["tasks"].__setitem__(0, "setup/7/1"),
                                     d["results"].__setitem__("setup/7/1", d["results"].pop("setup/0/1"))),
     "seed 7 is not among"),
    ("task day outside", lambda d: (d["tasks"].__setitem__(0, "setup/0/9"),
                                    d["results"].__setitem__("setup/0/9", d["results"].pop("setup/0/1"))),
     "outside 1..2"),
    ("shard field", _set(["shard"], "3/2"), "shard: must look like K/N"),
    ("tasks not a list", _set(["tasks"], "setup/0/1"), "lacks 'tasks'"),
    ("teach result extra", lambda d: first(d).__setitem__("learning_error", True), "unknown key 'learning_error'"),
]


@pytest.mark.parametrize("label, edit, field", TAMPERED, ids=[t[0] for t in TAMPERED])
def test_a_tampered_shard_is_one_line_naming_shard_and_field_and_nothing_is_written(run, shard_doc, tmp_path, label,
                                                                                    edit, field):
    doc = copy.deepcopy(shard_doc)
    edit(doc)
    shard = tmp_path / "tampered.json"
    shard.write_text(json.dumps(doc))
    out = tmp_path / "report"
    before = sorted(os.listdir(tmp_path))
    err = run("reproduce", "merge", shard, "--out", out, code=2).stderr
    assert err.startswith(f"error: {shard}") and field in err, err
    assert not out.exists() and sorted(os.listdir(tmp_path)) == before  # no staging directory left either
    assert not (tmp_path.parent / "x.png").exists()


def test_a_good_merge_writes_results_and_an_existing_out_keeps_its_other_files(run, shard_doc, tmp_path):
    shard = tmp_path / "s.json"
    shard.write_text(json.dumps(shard_doc))
    out = tmp_path / "report"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    (out / "results.json").write_text("old")
    doc = run.json("reproduce", "merge", shard, "--out", out)
    assert json.loads((out / "results.json").read_text()) == doc
    assert (out / "notes.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report", "s.json"]  # the staging directory is gone


def test_a_merge_that_fails_writing_leaves_out_as_it_was(run, shard_doc, tmp_path, monkeypatch):
    import errno

    import breakfast_cli.base.outputs as outputs

    shard = tmp_path / "s.json"
    shard.write_text(json.dumps(shard_doc))
    real = outputs.write_file

    def full(path, data, *a, **kw):
        if str(path).endswith("results.json"):
            raise outputs.os_error(path, OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)))
        return real(path, data, *a, **kw)

    monkeypatch.setattr(outputs, "write_file", full)
    import breakfast_cli.command_line.commands.reproduce_cmds as rc

    monkeypatch.setattr(rc, "write_file", full)
    out = tmp_path / "report"
    err = run("reproduce", "merge", shard, "--out", out, code=2).stderr
    assert "No space left on device" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]
