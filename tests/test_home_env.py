"""$BREAKFAST_HOME stands in for --home on every command: the same command on the same store
gives the same output and leaves the same files whichever of the two named the store; a
command that fails leaves the store as it was; the platform's data dir is never touched."""

from __future__ import annotations

import json
import re

import pytest
from typer.testing import CliRunner

from breakfast_cli.command_line.app import app
from conftest import snapshot

SHIPPED_SITE = __import__("pathlib").Path(__file__).resolve().parent.parent / "sim_scenes" / "sites" / "tidy"

# command -> (a run that works on a taught store, or None when it is too long for a test;
#             a run that fails; what to do first, on the taught store)
# A new command must be added here (test_every_command_is_listed).
COMMANDS = {
    "teach": (["teach", "porridge", "--items", "milk,bowl,spoon"], ["teach", "porridge", "--items", "milk,nope"], None),
    "eat": (["eat", "fruit-plate"], ["eat", "nope"], None),
    "serve": (["serve", "--seed", "1"], ["serve", "nope"], None),
    "simulate-days": (["simulate-days", "--days", "4"], ["simulate-days", "--preset", "large-20"], None),
    "graph": (["graph", "--format", "json"], ["graph", "--format", "nope"], None),
    "capture": (None, ["capture", "--look", "nowhere", "--out", "{tmp}/cap"], None),
    "calibrate": (None, ["calibrate", "--sim", "--poses", "0"], None),
    "gui": (None, ["gui", "--port", "70000"], None),
    "memory list": (["memory", "list"], ["memory", "list", "--nope"], None),
    "memory show": (["memory", "show", "honey-milk"], ["memory", "show", "nope"], None),
    "memory forget": (["memory", "forget", "honey-milk"], ["memory", "forget", "nope"], None),
    "memory export": (["memory", "export"], ["memory", "export", "--out", "{tmp}"], None),
    "memory rejected": (["memory", "rejected", "--forget", "1"], ["memory", "rejected", "--forget", "9"],
                        [["surprise", "--seed", "3"], ["surprise", "reject"]]),
    "stm show": (["stm", "show"], ["stm", "show", "--nope"], [["serve", "fruit-plate"]]),
    "stm clear": (["stm", "clear"], ["stm", "clear", "--nope"], [["serve", "fruit-plate"]]),
    "surprise": (["surprise", "--seed", "3"], ["surprise", "--count", "0"], None),
    "surprise accept": (["surprise", "accept"], ["surprise", "accept", "--which", "9"], [["surprise", "--seed", "3"]]),
    "surprise reject": (["surprise", "reject"], ["surprise", "reject", "--which", "9"], [["surprise", "--seed", "3"]]),
    "perception train": (None, ["perception", "train", "--images", "0"], None),
    "perception eval": (None, ["perception", "eval", "--images", "0"], None),
    "perception export": (None, ["perception", "export", "--images", "1", "--format", "nope", "--out", "{tmp}/ds"], None),
    "household show": (["household", "show"], ["household", "show", "--nope"], None),
    "site show": (["site", "show"], ["site", "show", "--nope"], None),
    "site import": (["site", "import", str(SHIPPED_SITE)], ["site", "import", "{tmp}/no-site"], None),
    "household update": (["household", "update"], ["--catalog", "{tmp}/missing.yaml", "household", "update"], None),
    "ros-driver": (None, ["ros-driver", "--household", "nope"], None),
    "record info": (None, ["record", "info", "{tmp}/missing.mcap"], None),
    "record export": (None, ["record", "export", "{tmp}/nope.mcap", "--lerobot", "{tmp}/dataset"], None),
    "study report": (None, ["study", "report", "{tmp}/nope.jsonl", "--out", "{tmp}/report"], None),
    "record layout": (["record", "layout", "--out", "{tmp}/layout.json"], ["record", "layout", "--out", "{tmp}"], None),
    "reproduce creativity": (["reproduce", "creativity", "--preset", "paper-7", "--samples", "20", "--seeds", "0..1"],
                             ["reproduce", "creativity", "--samples", "0"], None),
    "reproduce creativity-sweep": (["reproduce", "creativity-sweep", "--preset", "paper-7", "--jitters", "0,0.01",
                                    "--samples", "20", "--loo-samples", "5", "--seeds", "0..1"],
                                   ["reproduce", "creativity-sweep", "--jitters", "nope"], None),
    "reproduce creativity-loo": (["reproduce", "creativity-loo", "--preset", "paper-7", "--samples", "10", "--seeds", "0..1"],
                                 ["reproduce", "creativity-loo", "--seeds", "5..1"], None),
    "reproduce table1": (None, ["reproduce", "table1", "--seeds", "5..1"], None),
    "reproduce table2": (None, ["reproduce", "table2", "--days", "0"], None),
    "reproduce table3": (None, ["reproduce", "table3", "--robot", "nope"], None),
    "reproduce all": (None, ["reproduce", "all", "--out", "/dev/null/x"], None),
    "reproduce stm-sweep": (["reproduce", "stm-sweep", "--k", "1..3", "--users", "habitual", "--days", "20",
                             "--seeds", "0..1"], ["reproduce", "stm-sweep", "--k", "0"], None),
    "reproduce merge": (None, ["reproduce", "merge", "{tmp}/missing.json", "--out", "{tmp}/merged"], None),
}

STAMP = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?([+-]\d\d:\d\d|Z)?")  # taught_at, a day's "at"
TIMING = re.compile(r'"(seconds|wall_seconds|cpu_seconds|median_[a-z_]+)": [0-9.e-]+')


def leaf_commands():
    import typer.main

    def walk(cmd, path):
        subs = getattr(cmd, "commands", None)
        if subs is None:
            yield " ".join(path)
            return
        if path and cmd.invoke_without_command:
            yield " ".join(path)
        for name, sub in subs.items():
            yield from walk(sub, path + [name])

    return set(walk(typer.main.get_command(app), []))


def test_every_command_is_listed():
    assert set(COMMANDS) == leaf_commands()


def invoke(args, env_home, tmp):
    env = {"BREAKFAST_HOME": str(env_home) if env_home else "", "COLUMNS": "200"}
    return CliRunner().invoke(app, [a.replace("{tmp}", str(tmp)) for a in args], env=env)


def taught_store(path, before):
    res = invoke(["teach", "--from-file", "paper-7"], path, path.parent)
    assert res.exit_code == 0, res.stderr
    for step in before or []:
        res = invoke(step, path, path.parent)
        assert res.exit_code == 0, res.stderr


def normal(text: str, home) -> str:
    return TIMING.sub(r'"\1": T', STAMP.sub("STAMP", text.replace(str(home), "HOME")))


def normal_files(home, where) -> dict:
    return {name: normal(data.decode("utf-8", "replace"), where) for name, data in snapshot(home).items()}


@pytest.mark.parametrize("name", [n for n, (ok, _, _) in COMMANDS.items() if ok is not None])
def test_env_home_works_as_home_does(name, tmp_path, no_home):
    ok, _, before = COMMANDS[name]
    by_flag, by_env = tmp_path / "a" / "home", tmp_path / "b" / "home"
    for h in (by_flag, by_env):
        h.parent.mkdir()
        taught_store(h, before)
    decoy = tmp_path / "decoy"  # --home wins over $BREAKFAST_HOME, which then must stay untouched
    flag = invoke(["--home", str(by_flag), *ok, "--json"], decoy, by_flag.parent)
    env = invoke([*ok, "--json"], by_env, by_env.parent)
    assert (flag.exit_code, env.exit_code) == (0, 0), (flag.stderr, env.stderr)
    assert normal(env.stdout, by_env.parent) == normal(flag.stdout, by_flag.parent)
    assert normal_files(by_env, by_env.parent) == normal_files(by_flag, by_flag.parent)
    assert not decoy.exists() and not no_home.exists()


@pytest.mark.parametrize("name", list(COMMANDS))
def test_a_failed_command_leaves_the_env_home_as_it_was(name, tmp_path, no_home):
    _, bad, before = COMMANDS[name]
    home = tmp_path / "home"
    taught_store(home, before)
    files = snapshot(home)
    res = invoke(bad, home, tmp_path)
    assert res.exit_code == 2, (res.stdout, res.stderr)
    lines = [line for line in res.stderr.splitlines() if line.strip()]
    assert lines and "Traceback" not in res.stderr
    assert snapshot(home) == files and not no_home.exists()


def test_env_home_names_the_store_of_a_protocol(tmp_path, no_home):
    """simulate-days, symbolic and --sim: the store $BREAKFAST_HOME names is run on (a copy) and
    said in the JSON, as with --home; neither names one: a temporary store."""
    home = tmp_path / "home"
    taught_store(home, [["serve", "fruit-plate"]])
    doc = json.loads(invoke(["simulate-days", "--days", "2", "--json"], home, tmp_path).stdout)
    assert doc["store"] == {"mode": "copy", "home": str(home)} and doc["days"][0]["day"] == 2
    res = invoke(["simulate-days", "--days", "2", "--json"], None, tmp_path)
    assert json.loads(res.stdout)["store"] == {"mode": "temporary", "home": None}


def test_env_home_is_the_memory_of_a_sim_protocol(tmp_path, no_home):
    """simulate-days --sim plans on the memory of the store $BREAKFAST_HOME names (a shard with no
    task shows the plan without running a setup)."""
    import json

    home = tmp_path / "home"
    taught_store(home, [["teach", "porridge", "--items", "milk,bowl,spoon,honey"]])
    plans = {}
    for who, env_home in (("env", home), ("none", None)):
        out = tmp_path / f"{who}.json"
        res = invoke(["simulate-days", "--sim", "--days", "1", "--shard", "99/99", "--out", str(out), "--json"],
                     env_home, tmp_path)
        assert res.exit_code == 0, res.stderr
        plans[who] = json.loads(out.read_text())["config"]
    assert "porridge" in [b["name"] for b in plans["env"]["breakfasts"]] and plans["env"]["preset"] is None
    assert "porridge" not in [b["name"] for b in plans["none"]["breakfasts"]] and plans["none"]["preset"] == "paper-7"
