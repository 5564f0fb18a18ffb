"""The simulated robot through the CLI: contracts, STM logging, bad input (short runs for CI)."""


import pytest

from conftest import snapshot

OBJECT_KEYS = {"item", "delivered", "pe", "me", "ge", "user_fetch", "pose_error_m"}


@pytest.mark.slow
def test_serve_sim_contract_and_stm_log(run, taught):
    doc = run.json("serve", "milk-in-a-cup", "--sim", "--seed", "3")
    assert doc["breakfast"] == "milk-in-a-cup" and doc["reason"] == "requested" and doc["day"] == 1
    assert isinstance(doc["correct"], bool) and doc["sim_seconds"] > 0 and doc["wall_seconds"] > 0
    assert doc["timing"]["cpu_seconds"] > 0  # the compute the setup took (its thread and its hardware's)
    assert {o["item"] for o in doc["objects"]} == {"milk", "cup"}
    for o in doc["objects"]:
        assert set(o) >= OBJECT_KEYS
        assert not o["user_fetch"]  # milk and cup are graspable
        assert o["delivered"] == (not o["me"])
    assert doc["correct"] == all(o["delivered"] for o in doc["objects"])
    day = run.json("stm", "show")["window"][0]
    assert day["breakfast"] == "milk-in-a-cup" and day["correct"] == doc["correct"]
    # the realistic robot is the default, and it says how wrong its beliefs were
    r = doc["robot"]
    assert r["kind"] == "realistic" and r["household"] == "tidy"
    assert set(r["localisation_error_m"]) == {"mean", "max"} and r["localisation_error_m"]["max"] > 0
    assert r["camera_error_m"] > 0  # its camera mount is off (a per-robot flaw)
    for o in doc["objects"]:
        assert o["attempts"] >= 1 and (o["perceived_error_m"] is None or o["perceived_error_m"] >= 0)


@pytest.mark.slow
def test_the_ideal_robot_knows_itself_exactly(run, taught):
    doc = run.json("serve", "milk-in-a-cup", "--sim", "--seed", "3", "--robot", "ideal", "--no-recovery")
    assert doc["robot"]["kind"] == "ideal" and doc["robot"]["recovery"] is False
    assert doc["robot"]["localisation_error_m"] == {"mean": 0.0, "max": 0.0}
    assert doc["robot"]["camera_error_m"] == 0.0


@pytest.mark.parametrize("args, message", [
    (["--robot", "android"], "unknown robot 'android' (choices: realistic, ideal)"),
    (["--household", "castle"], "unknown household 'castle' (choices: tidy, cluttered)"),
    (["--robot-seed", "-1"], "--robot-seed must be an integer from 0"),
])
def test_bad_robot_options_are_one_line_errors(run, taught, args, message):
    before = snapshot(taught)
    err = run("serve", "milk-in-a-cup", "--sim", *args, code=2).stderr
    assert message in err and len(err.strip().splitlines()) == 1
    assert snapshot(taught) == before


def test_household_and_scene_together_is_an_error(run, taught, tmp_path):
    from breakfast_cli.resources import DEFAULT_SCENE

    err = run("--scene", DEFAULT_SCENE, "serve", "milk-in-a-cup", "--sim", "--household", "tidy", code=2).stderr
    assert "--household or --scene, not both" in err


@pytest.mark.slow
def test_serve_sim_reports_user_fetched_objects(run, taught, tmp_path):
    caps = tmp_path / "caps"
    doc = run.json("serve", "fruit-plate", "--sim", "--seed", "1", "--captures", caps)
    banana = next(o for o in doc["objects"] if o["item"] == "banana")
    assert banana["user_fetch"] and not banana["pe"] and not banana["ge"]
    assert (caps / "dining-final.png").exists()


@pytest.mark.slow
def test_simulate_days_sim_short_protocol(run):
    doc = run.json("simulate-days", "--sim", "--days", "2", "--stm-every", "2", "--seeds", "0..0")
    assert [d["reason"] for d in doc["days"]] == ["requested", "least-eaten"]
    assert doc["runs"][0]["seed"] == 0 and len(doc["accuracy"]["per_seed"]) == 1
    assert all("objects" in d and "correct" in d for d in doc["days"])
    assert sum(r["chosen"] for r in doc["summary"].values()) == 2
    assert doc["timing"]["median_wall_seconds"] > 0
    # what it touched: per setup, summed per seed and over the run
    for key in ("distractors", "other_objects", "knocked_over", "moved"):
        per_day = sum(d["contacts"][key] for d in doc["days"])
        assert doc["runs"][0]["contacts"][key] == per_day == doc["contacts"][key]
    grasped = [o for d in doc["days"] for o in d["objects"] if not o["user_fetch"]]
    assert all(o["views"] >= 1 for o in grasped)
    assert all(o["grasp"] is None or set(o["grasp"]) == {"axis", "approach"} for o in grasped)
    per_day = [d["timing"]["cpu_seconds"] for d in doc["days"]]
    assert min(per_day) > 0 and doc["timing"]["cpu_seconds"] == pytest.approx(sum(per_day), abs=0.02)
    assert doc["timing"]["median_cpu_seconds"] in per_day


@pytest.mark.parametrize(
    "args, message",
    [
        (["serve", "--captures", "x"], "needs --sim"),
        (["simulate-days", "--workers", "2"], "need --sim"),
        (["simulate-days", "--sim", "--seeds", "3..1"], "seeds must look like"),
        (["simulate-days", "--sim", "--workers", "0"], "--workers"),
        (["simulate-days", "--sim", "--preset", "nope"], "unknown preset"),
    ],
)
def test_sim_bad_input(run, taught, args, message):
    before = snapshot(taught)
    assert message in run(*args, code=2).stderr
    assert snapshot(taught) == before


def test_serve_sim_with_object_scene_lacks_logs_nothing(run, taught, tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text(
        "room: {size: [8, 6]}\ntables:\n"
        "  - {name: k, role: kitchen, center: [2, 0], size: [0.6, 1.2, 0.75], approach: [1.05, 0, 0]}\n"
        "  - {name: d, role: dining, center: [-2, 0], size: [0.8, 1.4, 0.75], approach: [-1.05, 0, 3.14159], slots: [[0.18, 0], [0.18, 0.25]]}\n"
        "objects: {milk: {table: k, at: [-0.1, 0]}}\n"
    )
    assert "cup" in run("--scene", scene, "serve", "milk-in-a-cup", "--sim", code=2).stderr
    assert run.json("stm", "show")["window"] == []


@pytest.mark.slow
def test_reproduce_all_writes_a_report(run, tmp_path):
    out = tmp_path / "report"
    doc = run.json("reproduce", "all", "--seeds", "0..0", "--days", "1", "--creativity-seeds", "0..1", "--out", out,
                   "--household", "tidy", "--video")
    text = (out / "report.md").read_text()
    for heading in ("Table I", "Table II", "Table III", "creativity", "Realistic robot, tidy household",
                    "Ideal robot, tidy household"):
        assert heading in text
    assert [(r["robot"], r["household"]) for r in doc["robots"]] == [("realistic", "tidy"), ("ideal", "tidy")]
    assert doc["robot"] == "realistic" and doc["household"] == "tidy"
    assert "wall s per setup" in text and "x the paper's pace" in text  # robot time vs robot time
    # the top report holds every table: Table III per robot beside the paper's, and the creativity summary
    assert text.count("### Table III") == 2 and "## Table III, the paper's" in text
    assert "## Simulated creativity experiments (2 seeds)" in text and "| per run |" in text
    assert "Yes" not in text and "| yes |" in text
    assert len(doc["table3"]["rows"]) == 5 and all(r["valid"] for r in doc["table3"]["rows"])
    assert len(doc["table1"]["rows"]) == 7
    assert list(out.glob("*/captures/**/dining-final.png"))  # one report per robot, each with its pictures
    # --video: the first setup of each robot filmed, its GIF in the top report and in its own
    films = sorted(out.glob("*/videos/*.gif"))
    assert [p.relative_to(out).as_posix() for p in films] == ["ideal-tidy/videos/seed-0-day-01.gif",
                                                             "realistic-tidy/videos/seed-0-day-01.gif"]
    for p in films:
        assert f"]({p.relative_to(out).as_posix()})" in text
        assert "](videos/seed-0-day-01.gif)" in (p.parent.parent / "report.md").read_text()


@pytest.mark.slow
def test_surprise_sim_sets_up_a_new_breakfast(run, taught):
    taught_sets = {tuple(b["items"]) for b in run.json("memory", "list")}
    doc = run.json("surprise", "--sim", "--seed", "4")
    assert tuple(doc["items"]) not in taught_sets
    assert doc["reason"] == "surprise" and isinstance(doc["correct"], bool)
    assert {o["item"] for o in doc["objects"]} == set(doc["items"])
    day = run.json("stm", "show")["window"][-1]
    assert day["reason"] == "surprise" and day["items"] == doc["items"]
    assert "needs --sim" in run("surprise", "--captures", "x", code=2).stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["reproduce", "table1", "--days", "0"], "--days"),
        (["reproduce", "table2", "--seeds", "x"], "seeds must look like"),
        (["reproduce", "all", "--workers", "0", "--days", "1"], "--workers"),
    ],
)
def test_reproduce_bad_input(run, args, message, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert message in run(*args, code=2).stderr
    assert not (tmp_path / "report").exists()
