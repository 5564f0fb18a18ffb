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


def complete(words: str, home=None) -> list[str]:
    """What bash completion offers for the last word of ``words`` (typer's protocol, as the
    script `breakfast --show-completion bash` installs calls it)."""
    from typer.testing import CliRunner

    from breakfast_cli.cli import app

    env = {"_BREAKFAST_COMPLETE": "complete_bash", "COMP_WORDS": words, "COMP_CWORD": str(len(words.split(" ")) - 1)}
    if home is not None:
        env["BREAKFAST_HOME"] = str(home)
    result = CliRunner().invoke(app, [], prog_name="breakfast", env=env)
    assert result.exit_code == 0 and not result.stderr, result.stderr
    return result.stdout.split()


PAPER7 = ["milk-in-a-cup", "milk-and-banana", "cereal-with-milk", "banana-cereal", "honey-cereal", "honey-milk",
          "fruit-plate"]


@pytest.mark.parametrize("words, offered", [
    ("breakfast serve ", PAPER7),
    ("breakfast serve honey-", ["honey-cereal", "honey-milk"]),
    ("breakfast memory show f", ["fruit-plate"]),
    ("breakfast memory forget milk-", ["milk-in-a-cup", "milk-and-banana"]),
    ("breakfast eat b", ["banana-cereal"]),
    ("breakfast serve --sim --household ", ["tidy", "cluttered"]),
    ("breakfast perception export --household c", ["cluttered"]),
    ("breakfast serve --robot ", ["realistic", "ideal"]),
    ("breakfast reproduce all --robot i", ["ideal"]),
    ("breakfast graph --format ", ["text", "json", "dot", "png"]),
    ("breakfast perception export --format ", ["yolo", "coco"]),
])
def test_completion_offers_names_and_choices(taught, words, offered):
    assert complete(words) == offered


def test_completion_reads_the_store_the_line_names(run, taught, tmp_path):
    other = tmp_path / "other"
    run("--home", other, "teach", "porridge", "--items", "milk,bowl,spoon")
    assert complete(f"breakfast --home {other} serve ") == ["porridge"]
    assert complete("breakfast serve p", home=other) == ["porridge"]
    (other / "memory.yaml").write_text("breakfasts: [ {name: x")  # broken: nothing offered, no error in the line
    assert complete(f"breakfast --home {other} eat ") == []
    assert complete(f"breakfast --home {tmp_path / 'none'} serve ") == [] and not (tmp_path / "none").exists()


def test_completed_choices_are_the_accepted_ones():
    from breakfast_cli import completion
    from breakfast_cli.commands.creativity_cmds import FORMATS as GRAPH_FORMATS
    from breakfast_cli.perception.export import FORMATS
    from breakfast_cli.resources import HOUSEHOLDS

    assert completion.EXPORT_FORMATS == FORMATS and complete("breakfast graph --format ") == list(GRAPH_FORMATS)
    assert completion.households("") == list(HOUSEHOLDS)


def run_with_stderr_on_a_pty(args, tty: bool = True) -> tuple[int, str, str]:
    """`breakfast ARGS` in a fresh process whose stderr is a terminal (a pty) or a pipe; stdout
    is a pipe.  Returns (exit code, stdout, what reached stderr)."""
    import os
    import pty
    import select
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("FORCE_COLOR", "NO_COLOR", "TTY_COMPATIBLE",
                                                            "TTY_INTERACTIVE", "FORCE_TERMINAL")}
    env["TERM"] = "xterm-256color"
    cmd = [sys.executable, "-m", "breakfast_cli", *args]
    if not tty:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
        return proc.returncode, proc.stdout, proc.stderr
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, env=env)
    os.close(slave)
    seen = []
    try:
        while True:  # drain the pty while the command runs (a full pty would block it)
            if select.select([master], [], [], 0.2)[0]:
                try:
                    data = os.read(master, 65536)
                except OSError:  # EIO: the other end is closed
                    break
                if not data:
                    break
                seen.append(data)
            elif proc.poll() is not None:
                break
        out = proc.stdout.read().decode()
        proc.wait(timeout=300)
    finally:
        os.close(master)
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, out, b"".join(seen).decode("utf-8", "replace")


@pytest.fixture
def banana(run):
    run("teach", "banana-only", "--items", "banana")  # the user brings it: the shortest setup there is
    return "banana-only"


def test_serve_sim_shows_its_step_on_a_terminal(banana):
    code, out, err = run_with_stderr_on_a_pty(["serve", banana, "--sim"])
    assert code == 0 and "breakfast correct" in out
    assert "serve --sim: building the household" in err and "banana" in err  # the robot's step, as it goes
    assert "serve --sim" not in out


@pytest.mark.parametrize("args, tty", [(["--json"], True), ([], False)], ids=["json-on-a-terminal", "not-a-terminal"])
def test_serve_sim_step_line_is_never_in_json_or_a_pipe(banana, args, tty):
    import json

    code, out, err = run_with_stderr_on_a_pty(["serve", banana, "--sim", *args], tty=tty)
    assert code == 0 and err == ""
    if args:
        assert json.loads(out)["breakfast"] == banana


def test_reproduce_all_says_how_long_and_quick_is_one_seed_few_days(run, tmp_path):
    """The time is stated before the work starts; --quick plans one seed of five days (shard 99/99
    of its 17 tasks holds none, so the plan is written without a setup run)."""
    import json

    from typer.testing import CliRunner

    from breakfast_cli.cli import app

    shard = tmp_path / "s.json"
    res = CliRunner().invoke(app, ["reproduce", "all", "--quick", "--robot", "ideal", "--household", "tidy",
                                   "--shard", "99/99", "--out", str(shard)])
    assert res.exit_code == 0, res.stderr
    said = res.stderr.splitlines()[0]
    assert said.startswith("reproduce all: 1 robot and household run: 5 setups, 7 teaching trials, 5 surprises")
    assert "expect" in said and "idle machine" in said
    config = json.loads(shard.read_text())["config"]
    assert (config["seeds"], config["days"], len(config["creativity_seeds"])) == ([0], 5, 10)
    # options given win over --quick's; the full run names its size, and --json says nothing on stderr
    res = CliRunner().invoke(app, ["reproduce", "all", "--quick", "--days", "7", "--robot", "ideal", "--household",
                                   "tidy", "--shard", "99/99", "--out", str(shard), "--json"])
    assert res.exit_code == 0 and res.stderr == "" and json.loads(shard.read_text())["config"]["days"] == 7
    res = CliRunner().invoke(app, ["reproduce", "all", "--shard", "99/99", "--robot", "ideal", "--household", "tidy",
                                   "--out", str(shard)])
    assert "45 setups, 21 teaching trials, 5 surprises" in res.stderr
