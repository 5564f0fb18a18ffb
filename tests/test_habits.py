"""Users' habits (issue 8, item 5): completion, --json everywhere, plurals, 80-column
tables, and memory.yaml keeping its file mode."""

import json
import os
import stat

import pytest
from typer.testing import CliRunner

from breakfast_cli.cli import app


def test_shell_completion_is_offered(run, monkeypatch):
    # the shell named, not detected: shellingham finds none when pytest has no shell ancestor
    monkeypatch.setenv("_TYPER_COMPLETE_TEST_DISABLE_SHELL_DETECTION", "1")
    assert "--install-completion" in run("--help").stdout
    result = CliRunner().invoke(app, ["--show-completion", "bash"], prog_name="breakfast")
    assert result.exit_code == 0 and "_BREAKFAST_COMPLETE" in result.stdout


def test_json_on_memory_export_and_stm_clear(run, taught, tmp_path):
    run("serve", "fruit-plate")
    doc = json.loads(run("memory", "export", "--json").stdout)
    assert len(doc["breakfasts"]) == 7 and doc["schema_version"] == 1
    out = tmp_path / "mine.json"
    assert run.json("memory", "export", "--out", out) == {"out": str(out), "breakfasts": 7}
    assert run.json("stm", "clear") == {"cleared_days": 1, "k": 5}
    # a JSON export reads back with teach --from-file (JSON is YAML)
    run("memory", "forget", "fruit-plate")
    assert len(run.json("teach", "--from-file", out, "--replace")) == 7


def test_every_command_takes_json():
    import typer.main

    def leaves(cmd, path):
        if hasattr(cmd, "commands"):  # a group
            for name, sub in cmd.commands.items():
                yield from leaves(sub, path + [name])
        else:
            yield path, cmd

    missing = [" ".join(p) for p, cmd in leaves(typer.main.get_command(app), [])
               if not any("--json" in getattr(o, "opts", ()) for o in cmd.params)]
    assert missing == [], missing


def test_plural_forms(run, home, tmp_path):
    def words(*args):  # titles wrap at narrow widths
        return " ".join(run(*args).stdout.split())

    one = tmp_path / "one.yaml"
    one.write_text("breakfasts:\n  - {name: tea-time, items: [tea, mug]}\n")
    assert "taught 1 breakfast into" in words("teach", "--from-file", one)
    assert "1 breakfast in" in words("memory", "list")
    run("eat", "tea-time", "--stm-days", "1")
    assert "last 1 day (next" in words("stm", "show")
    assert "1 day, STM every day" in words("simulate-days", "--days", "1", "--stm-every", "1")  # on the store's one
    assert "exported 1 breakfast to" in words("memory", "export", "--out", tmp_path / "e.yaml")


TABLE_COMMANDS = [
    ["memory", "list"], ["memory", "show", "cereal-with-milk"], ["serve"], ["stm", "show"],
    ["simulate-days", "--days", "6"], ["surprise", "--count", "3", "--explain", "--seed", "1"],
    ["graph"], ["reproduce", "creativity", "--seeds", "0..2"], ["reproduce", "creativity-loo", "--seeds", "0..1"],
    ["reproduce", "creativity-sweep", "--seeds", "0..1", "--jitters", "0,0.01"], ["household", "show"],
]


@pytest.mark.parametrize("args", TABLE_COMMANDS, ids=[" ".join(a) for a in TABLE_COMMANDS])
def test_tables_fit_80_columns(run, home, monkeypatch, args):
    monkeypatch.setenv("COLUMNS", "80")
    run("teach", "--from-file", "large-20")
    out = run(*args).stdout
    # a path printed whole is as long as the test's temporary directory (longer under
    # pytest-xdist's worker directories); it is not a table and must not be folded
    lines = [line for line in out.splitlines() if not line.startswith(f"home: {home}")]
    assert max(len(line) for line in lines) <= 80
    assert "…" not in out  # nothing cut off


def test_sim_tables_fit_80_columns(monkeypatch, capsys):
    from breakfast_cli.commands.reproduce_cmds import _rich, table3_rows
    from breakfast_cli.commands.serve_cmds import print_outcome
    from breakfast_cli.cli_support import console

    monkeypatch.setenv("COLUMNS", "80")
    objects = [{"item": n, "delivered": i % 2 == 0, "pe": i == 1, "me": i % 2 == 1, "ge": False, "user_fetch": i == 4,
                "pose_error_m": 0.012 * i} for i, n in enumerate(["peanut_butter", "cereal", "granola", "milk", "bowl"])]
    print_outcome({"objects": objects, "correct": False, "sim_seconds": 157.0, "wall_seconds": 8.7})
    rows = [{"seed": 0, "items": ["milk", "cereal", "bowl", "spoon", "banana", "honey"], "valid": True, "repaired": True,
             "learning_error": 0, "pe": 1, "me": 0, "correct": True}]
    console().print(_rich("Table III (ours): surprises the robot created and set up", *table3_rows({"rows": rows})))
    out = capsys.readouterr().out
    assert max(len(line) for line in out.splitlines()) <= 80 and "…" not in out


def test_memory_yaml_keeps_its_mode(run, home):
    run("teach", "a", "--items", "milk,cup")
    path = home / "memory.yaml"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask  # as a plain create would make it, not 0600
    for mode, utensil in ((0o600, "bowl"), (0o640, "glass"), (0o644, "mug")):
        path.chmod(mode)
        run("teach", f"b{mode:o}", "--items", f"milk,{utensil}")
        assert stat.S_IMODE(path.stat().st_mode) == mode
    (home / "stm.json").touch()
    (home / "stm.json").chmod(0o600)
    (home / "stm.json").write_text('{"k": 5, "days": []}')
    run("serve", "a")
    assert stat.S_IMODE((home / "stm.json").stat().st_mode) == 0o600
