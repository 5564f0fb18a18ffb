"""Every bad input: one line on stderr, exit 2, no traceback, store unchanged."""

import json

import pytest

from conftest import snapshot

BAD_COMMANDS = [
    (["teach", "x", "--items", "milk,cupp"], "did you mean 'cup'"),
    (["teach", "x", "--items", ""], "empty item list"),
    (["teach", "x", "--items", "milk,,cup"], "empty item name"),
    (["teach", "x", "--items", "milk,milk"], "listed twice"),
    (["teach", "x", "--items", "cup,bowl"], "no food"),
    (["teach", "a/b", "--items", "milk"], "path separators"),
    (["teach", "a\\b", "--items", "milk"], "path separators"),
    (["teach", "", "--items", "milk"], "must not be empty"),
    (["teach", "x"], "needs NAME and --items"),
    (["teach", "x", "--items", "milk", "--from-file", "paper-7"], "not both"),
    (["teach", "--from-file", "no-such-preset"], "unknown preset"),
    (["teach", "milk-in-a-cup", "--items", "milk,glass"], "--replace"),
    (["serve", "porridge"], "no breakfast named"),
    (["serve", "--stm-days", "0"], "at least 1 day"),
    (["eat", "porridge"], "no breakfast named"),
    (["memory", "show", "porridge"], "no breakfast named"),
    (["memory", "forget", "porridge"], "no breakfast named"),
    (["simulate-days", "--days", "0"], "--days"),
    (["simulate-days", "--stm-days", "0"], "at least 1 day"),
    (["simulate-days", "--stm-every", "0"], "--stm-every"),
    (["simulate-days", "--preset", "nope"], "unknown preset"),
]


@pytest.mark.parametrize("args, message", BAD_COMMANDS, ids=[" ".join(a) for a, _ in BAD_COMMANDS])
def test_bad_input_is_one_line_exit_2_store_unchanged(run, taught, args, message):
    run("serve", "fruit-plate")  # so the STM file exists too
    before = snapshot(taught)
    result = run(*args, code=2)
    assert message in result.stderr
    assert snapshot(taught) == before


def test_serving_with_empty_memory(run, home):
    result = run("serve", code=2)
    assert "no breakfasts are taught" in result.stderr
    assert not home.exists()  # a failed serve creates nothing


@pytest.mark.parametrize(
    "filename, text, message",
    [
        ("memory.yaml", "breakfasts: [ {name: x", "not valid YAML"),
        ("memory.yaml", "breakfasts:\n  - {name: x, items: [milk, unicorn]}\n", "unicorn"),
        ("memory.yaml", "breakfasts:\n  - {name: x}\n", "list of items"),
        ("memory.yaml", "- just a list\n", "expected a mapping"),
        ("memory.yaml", "schema_version: 99\nbreakfasts: []\n", "newer breakfast-cli"),
        ("stm.json", "{not json", "not valid JSON"),
        ("stm.json", json.dumps({"schema_version": 2, "k": 5, "days": []}), "newer breakfast-cli"),
        ("stm.json", json.dumps({"k": 0, "days": []}), "k must be"),
        ("stm.json", json.dumps({"k": 5, "days": [{"day": 2, "breakfast": "x", "reason": "requested"}, {"day": 1, "breakfast": "x", "reason": "requested"}]}), "above the previous"),
    ],
)
def test_broken_store_files_are_named(run, taught, filename, text, message):
    (taught / filename).write_text(text)
    before = snapshot(taught)
    result = run("serve", code=2)
    assert message in result.stderr and filename in result.stderr
    assert snapshot(taught) == before


def test_unwritable_home(run, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a directory")
    result = run("--home", blocker / "home", "teach", "x", "--items", "milk", code=2)
    assert "cannot create home" in result.stderr
    result = run("--home", blocker, "teach", "x", "--items", "milk", code=2)
    assert "not a directory" in result.stderr
    assert blocker.read_text() == "not a directory"


def test_usage_errors_exit_2(run):
    run("serve", "--seed", "many", code=2)
    run("no-such-command", code=2)
