"""What a new user tripped over in their first hour: a title split mid-phrase, a column shown
twice, "Yes" spelled two ways, no completion for names, a silent `serve --sim`."""

from __future__ import annotations

import re

import pytest


def test_stm_show_title_is_one_line_in_80_columns(run, taught, monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    run("serve", "fruit-plate")
    out = run("stm", "show").stdout
    assert "short-term memory: last 5 days (next is day 2)" in out.splitlines()[0]
    assert max(len(line) for line in out.splitlines()) <= 80


def test_memory_list_names_the_origin_once(run, taught, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    run("surprise", "--seed", "3")
    run("surprise", "accept")
    lines = run("memory", "list").stdout.splitlines()
    header = next(line for line in lines if "breakfast" in line and "items" in line)
    assert "origin" not in header or "source" not in header  # one column, not two saying the same
    assert "taught from" in header
    (row,) = [line for line in lines if "surprise-1" in line]
    assert row.count("surprise") == 2  # its name, and once how it came
    assert all(re.search(r"\bpreset\b", line) for line in lines if "milk-in-a-cup" in line)
    # the JSON is as it was
    listed = {b["name"]: b for b in run.json("memory", "list")}
    assert set(listed["surprise-1"]) == {"name", "items", "origin"} and listed["surprise-1"]["origin"] == "surprise"


def test_table_three_spells_yes_one_way():
    from breakfast_cli.commands.reproduce_cmds import _markdown, paper_table3_rows, table3_rows

    rows = [{"seed": 0, "items": ["milk", "cup"], "valid": v, "repaired": r, "learning_error": 0, "pe": "0/1",
             "me": "0/1", "correct": c} for v, r, c in ((True, False, True), (False, True, False))]
    ours, theirs = table3_rows({"rows": rows}), paper_table3_rows()
    cells = [str(c) for _, body in (ours, theirs) for row in body for c in row]
    assert "yes" in cells and "no" in cells
    assert not {"Yes", "No", "YES", "True", "False"} & set(cells)
    text = _markdown(*ours) + _markdown(*theirs)
    assert "Yes" not in text and "| yes |" in text
