"""surprise accept | reject, memory rejected, origin, --rules-from (issue 11), end to end through the CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest
import yaml

from conftest import snapshot

from breakfast_cli.creativity import learn_rules, surprise
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.resources import preset_path
from breakfast_cli.memory.episodic import load_preset

CAT = load_catalog()
PAPER7 = [b.items for b in load_preset(preset_path("paper-7"), CAT)]


def items_of(run):
    return {b["name"]: tuple(b["items"]) for b in run.json("memory", "list")}


def test_accept_teaches_it_with_origin_surprise(run, taught):
    proposed = run.json("surprise", "--seed", "3")
    doc = run.json("surprise", "accept")
    assert doc == {"name": "surprise-1", "items": proposed["items"], "origin": "surprise"}
    listed = {b["name"]: b for b in run.json("memory", "list")}
    assert listed["surprise-1"]["origin"] == "surprise" and listed["milk-in-a-cup"]["origin"] == "taught"
    assert run.json("memory", "show", "surprise-1")["origin"] == "surprise"
    assert "origin: surprise" in run("memory", "show", "surprise-1").stdout
    # the next surprise treats it as known, and the next default name is the next free one
    assert run.json("surprise", "--seed", "3")["items"] != proposed["items"]
    assert run.json("surprise", "accept")["name"] == "surprise-2"
    result = run("surprise", "accept", code=2)  # accepting twice
    assert "already accepted as 'surprise-2'" in result.stderr


def test_accept_with_a_name(run, taught):
    proposed = run.json("surprise", "--seed", "8")
    assert run.json("surprise", "accept", "--name", "my treat")["name"] == "my treat"
    assert items_of(run)["my treat"] == tuple(proposed["items"])


def test_reject_is_never_proposed_again_until_forgotten(run, taught):
    first = run.json("surprise", "--seed", "3")
    assert run.json("surprise", "reject") == {"items": first["items"], "rejected": True}
    listed = run.json("memory", "rejected")
    assert [r["items"] for r in listed] == [first["items"]]
    again = run.json("surprise", "--seed", "3")  # the same seed would give the same set first
    assert again["items"] != first["items"]
    assert "1 rejected by user" in " ".join(run("surprise", "--seed", "3", "--explain").stdout.split())
    assert run.json("memory", "rejected", "--forget", ",".join(first["items"])) == {"items": first["items"], "forgotten": True}
    assert run.json("memory", "rejected") == []
    assert run.json("surprise", "--seed", "3")["items"] == first["items"]
    assert len(items_of(run)) == 7  # a rejection teaches nothing


def test_forget_by_number_and_count_with_which(run, taught):
    docs = run.json("surprise", "--seed", "1", "--count", "3")
    run("surprise", "reject", "--which", "3")
    run("surprise", "reject", "--which", "1")
    assert [r["items"] for r in run.json("memory", "rejected")] == [docs[2]["items"], docs[0]["items"]]
    assert "2 rejected surprises (" in run("memory", "rejected").stdout
    assert run.json("surprise", "accept")["items"] == docs[1]["items"]  # the one left needs no --which
    run("memory", "rejected", "--forget", "1")
    assert [r["items"] for r in run.json("memory", "rejected")] == [docs[0]["items"]]
    assert "1 rejected surprise (" in run("memory", "rejected").stdout  # one, not "1 ... surprises"


def first_rule_changing_surprise(run):
    """A seed whose surprise, once accepted, changes the rules learned from all of memory."""
    taught_graph = learn_rules(PAPER7, CAT).to_json()
    for seed in range(60):
        items = tuple(surprise(PAPER7, CAT, seed=seed)[0].items)
        if learn_rules(PAPER7 + [items], CAT).to_json() != taught_graph:
            return seed, items
    raise AssertionError("no surprise in 60 seeds changes the rules")


@pytest.mark.slow
def test_rules_from_taught_or_all(run, taught):
    seed, items = first_rule_changing_surprise(run)
    run("surprise", "--seed", seed)
    run("surprise", "accept", "--name", "liked")
    memory = PAPER7 + [items]
    assert run.json("graph") == learn_rules(PAPER7, CAT).to_json()  # default: only what the user taught
    assert run.json("graph", "--rules-from", "all") == learn_rules(memory, CAT).to_json() != run.json("graph")
    # surprise: the Gaussian and the novelty check use all of memory; the rules follow --rules-from
    differ = False
    for s in range(20):
        by_taught = run.json("surprise", "--seed", s)["items"]
        by_all = run.json("surprise", "--seed", s, "--rules-from", "all")["items"]
        assert by_taught == list(surprise(memory, CAT, seed=s, rules_memory=PAPER7)[0].items)
        assert by_all == list(surprise(memory, CAT, seed=s)[0].items)
        assert learn_rules(PAPER7, CAT).is_valid(by_taught) and learn_rules(memory, CAT).is_valid(by_all)
        differ |= by_taught != by_all
    assert differ


def test_old_memory_files_read_as_taught_and_bad_origin_is_named(run, home):
    home.mkdir()
    (home / "memory.yaml").write_text("schema_version: 1\nbreakfasts:\n  - {name: drink, items: [milk, cup]}\n")
    assert run.json("memory", "list") == [{"name": "drink", "items": ["milk", "cup"], "origin": "taught"}]
    (home / "memory.yaml").write_text("breakfasts:\n  - {name: drink, items: [milk, cup], origin: robot}\n")
    result = run("memory", "list", code=2)
    assert "memory.yaml: breakfast 1: origin must be one of taught, surprise" in result.stderr


def test_export_keeps_the_origin(run, taught, tmp_path):
    run("surprise", "--seed", "3")
    run("surprise", "accept", "--name", "liked")
    out = tmp_path / "mine.yaml"
    run("memory", "export", "--out", out)
    assert [b.get("origin") for b in yaml.safe_load(out.read_text())["breakfasts"]][-2:] == [None, "surprise"]
    run("--home", tmp_path / "other", "teach", "--from-file", out)
    assert run.json("--home", tmp_path / "other", "memory", "list") == run.json("memory", "list")


BAD = [
    ([], ["surprise", "accept"], "no surprise is pending to accept"),
    ([], ["surprise", "reject"], "no surprise is pending to reject"),
    (["--seed", "3"], ["surprise", "accept", "--name", "milk-in-a-cup"], "'milk-in-a-cup' is already taught"),
    (["--seed", "3"], ["surprise", "accept", "--name", "a/b"], "path separators"),
    (["--seed", "3"], ["surprise", "accept", "--which", "0"], "--which must be at least 1"),
    (["--seed", "3"], ["surprise", "reject", "--which", "2"], "no pending surprise number 2"),
    (["--seed", "3", "--count", "2"], ["surprise", "accept"], "2 surprises are pending (1, 2)"),
    (["--seed", "3"], ["surprise", "--seed", "1", "accept"], "options of `surprise` go without `accept`"),
    (["--seed", "3"], ["surprise", "--rules-from", "mine"], "--rules-from must be one of taught, all"),
    (["--seed", "3"], ["graph", "--rules-from", "mine"], "--rules-from must be one of taught, all"),
    (["--seed", "3"], ["memory", "rejected", "--forget", "1"], "no rejected surprises"),
]


@pytest.mark.parametrize("propose, args, message", BAD)
def test_bad_input_is_one_line_exit_2_store_unchanged(run, taught, propose, args, message):
    if propose:
        run("surprise", *propose)
    before = snapshot(taught)
    result = run(*args, code=2)
    assert message in result.stderr
    assert snapshot(taught) == before


def test_forget_a_set_that_is_not_rejected(run, taught):
    run("surprise", "--seed", "3")
    run("surprise", "reject")
    before = snapshot(taught)
    assert "no rejected set number 4" in run("memory", "rejected", "--forget", "4", code=2).stderr
    assert "not a rejected set" in run("memory", "rejected", "--forget", "milk,cup", code=2).stderr
    assert "unicorn" in run("memory", "rejected", "--forget", "unicorn", code=2).stderr
    assert snapshot(taught) == before


def test_a_failed_surprise_proposes_nothing(run, home):
    run("surprise", code=2)  # nothing taught
    assert not home.exists()
    run("teach", "drink", "--items", "milk,cup")
    run("surprise", code=2)  # one breakfast cannot make a Gaussian
    assert not (home / "surprises.json").exists()


# Two real processes answer the same proposal at the same moment: both import everything first,
# then wait for a start file, so they race for the store's lock, not for Python's start-up.
WORKER = textwrap.dedent(
    """
    import os, sys, time
    from breakfast_cli.command_line.entry import main
    import breakfast_cli.memory.surprises, breakfast_cli.house.catalog, filelock, yaml  # noqa: F401
    print("ready", flush=True)
    while not os.path.exists(sys.argv[1]):
        time.sleep(0.0005)
    sys.argv = ["breakfast", *sys.argv[2:]]
    main()
    """
)


@pytest.mark.parametrize("verbs", [("accept", "reject"), ("reject", "accept"), ("accept", "accept")])
def test_concurrent_answers_exactly_one_wins(run, tmp_path, verbs):
    home, go = tmp_path / "shared", tmp_path / "go"
    run("--home", home, "teach", "--from-file", "paper-7")
    proposed = run.json("--home", home, "surprise", "--seed", "3")["items"]
    procs = [
        subprocess.Popen([sys.executable, "-c", WORKER, str(go), "--home", str(home), "surprise", verb, "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ))
        for verb in verbs
    ]
    for p in procs:
        assert p.stdout.readline().strip() == "ready"
    go.write_text("")
    outs = [p.communicate(timeout=120) for p in procs]
    codes = [p.returncode for p in procs]
    assert sorted(codes) == [0, 2], outs
    winner = verbs[codes.index(0)]
    loser_err = outs[codes.index(2)][1].strip().splitlines()
    assert len(loser_err) == 1 and loser_err[0].startswith("error: no surprise is pending")
    assert json.loads(outs[codes.index(0)][0])["items"] == proposed
    memory = {b["name"]: b for b in run.json("--home", home, "memory", "list")}
    rejected = run.json("--home", home, "memory", "rejected")
    if winner == "accept":
        assert memory["surprise-1"]["items"] == proposed and len(memory) == 8 and rejected == []
    else:
        assert len(memory) == 7 and [r["items"] for r in rejected] == [proposed]
    assert json.loads((home / "surprises.json").read_text())["pending"] == []


@pytest.mark.slow
def test_accept_and_reject_after_the_robot_set_the_table(run, taught):
    docs = run.json("surprise", "--sim", "--seed", "3", "--count", "2")
    assert [d["day"] for d in docs] == [1, 2] and all(d["reason"] == "surprise" for d in docs)
    out = run("surprise", "accept", "--which", "1", "--name", "robot-made")
    assert "day 1, when the robot set it up, is now logged as 'robot-made'" in out.stdout
    assert run.json("surprise", "reject", "--which", "2")["items"] == docs[1]["items"]
    window = run.json("stm", "show")["window"]
    assert [(d["breakfast"], d["reason"]) for d in window] == [("robot-made", "surprise"), ("surprise", "surprise")]
    assert window[0]["correct"] == docs[0]["correct"]
    assert run.json("stm", "show")["counts"]["robot-made"] == 1  # the STM knows it was eaten
    assert items_of(run)["robot-made"] == tuple(docs[0]["items"])
    assert [r["items"] for r in run.json("memory", "rejected")] == [docs[1]["items"]]


@pytest.mark.parametrize(
    "text, message",
    [
        ("{not json", "not valid JSON"),
        ('{"pending": 3}', "'pending' and 'rejected' must be lists"),
        ('{"pending": [{"n": 1, "items": []}]}', "pending surprise 1: 'items' must be a non-empty list"),
        ('{"schema_version": 99, "pending": []}', "newer breakfast-cli"),
    ],
)
def test_a_broken_surprises_file_is_named(run, taught, text, message):
    (taught / "surprises.json").write_text(text)
    before = snapshot(taught)
    result = run("surprise", "accept", code=2)
    assert "surprises.json" in result.stderr and message in result.stderr
    assert snapshot(taught) == before
