"""The study side of `breakfast gui`: the log's order and fields, `study report`, the page's
string table, the surprise's words, the URLs printed for a tablet (no server, no browser)."""

from __future__ import annotations

import csv
import json
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from breakfast_cli.gui.study_log import Session, StudyLog

STATIC = Path(__file__).resolve().parent.parent / "breakfast_cli" / "gui" / "static"
SESSION_FIELDS = {"participant", "session", "condition", "seed", "robot_seed", "robot", "household", "sim", "version"}


def _lines(home: Path) -> list[dict]:
    return [json.loads(line) for line in (home / "gui_log.jsonl").read_text().splitlines()]


def test_log_lines_in_request_order_with_the_session(tmp_path):
    """A refused request answered before the long Bring it met is written after it; every line
    names the session; a request still running at the end is said so before session-end."""
    s = Session("P01", "s-1", "robot-first", 3, 0, "realistic", "tidy", True, "0.1.0")
    log = StudyLog(tmp_path, s)
    log.start({"record": None})
    bring = log.ticket("bring")
    refused = log.ticket("bring")
    log.finish(refused, "bring", {"name": "toast"}, {"ok": False, "status": 409, "error": "the robot is busy"})
    assert [e["action"] for e in _lines(tmp_path)] == ["session-start"]  # held until the Bring before it is done
    log.finish(bring, "bring", {}, {"ok": True, "status": 200, "breakfast": "toast"}, page=1)
    hung = log.ticket("surprise-bring")
    log.close()
    lines = _lines(tmp_path)
    assert [(e["seq"], e["action"], e["outcome"]["status"]) for e in lines] == [
        (1, "session-start", 200), (2, "bring", 200), (3, "bring", 409), (4, "surprise-bring", 503), (5, "session-end", 200)]
    assert hung == 4 and lines[1]["page"] == 1 and "page" not in lines[2]
    for e in lines:
        assert {k: e[k] for k in SESSION_FIELDS} == s.fields()
        assert e["time"] <= e["finished"]


def _session_log(home: Path, participant: str, condition: str, outcomes: list[tuple[str, dict, dict]]) -> Path:
    log = StudyLog(home, Session(participant, f"s-{participant}", condition, 0, 0, "realistic", None, True, "0.1.0"))
    log.start()
    log.event("page-load", {"page": 1}, page=1)
    for action, inputs, outcome in outcomes:
        log.finish(log.ticket(action), action, inputs, outcome)
    log.close()
    return log.path


def _run(correct: bool, errors=()):
    objects = [{"item": "milk", "pe": "pe" in errors, "me": "me" in errors, "ge": "ge" in errors},
               {"item": "cup", "pe": False, "me": False, "ge": False}]
    return {"ok": True, "status": 200, "breakfast": "milk-in-a-cup", "items": ["milk", "cup"], "reason": "requested",
            "day": 1, "correct": correct, "objects": objects, "record": {"path": "/r/P01_s_002-bring.mcap"}}


def test_study_report(run, tmp_path):
    a = _session_log(tmp_path / "P01", "P01", "A", [
        ("teach", {"name": "toast", "items": ["bread"]}, {"ok": True, "status": 200, "name": "toast", "items": ["bread"]}),
        ("bring", {"name": "milk-in-a-cup"}, _run(True)),
        ("bring", {}, _run(False, ("pe", "ge"))),
        ("surprise", {}, {"ok": True, "status": 200, "items": ["bread", "jam", "knife"]}),
        ("accept", {"name": "jam-toast"}, {"ok": True, "status": 200, "name": "jam-toast"}),
    ])
    b = _session_log(tmp_path / "P02", "P02", "B", [
        ("bring", {"name": "mlik"}, {"ok": False, "status": 400, "error": "no breakfast 'mlik'"}),
        ("surprise", {}, {"ok": True, "status": 200, "items": ["cereal", "bowl", "spoon"]}),
        ("reject", {}, {"ok": True, "status": 200, "items": ["cereal", "bowl", "spoon"]}),
        ("surprise-bring", {}, {**_run(True), "reason": "surprise"}),
    ])
    out = tmp_path / "report"
    doc = run.json("study", "report", a, b, "--out", out)
    assert doc["files"] == ["actions.csv", "participants.csv", "accuracy.png", "errors.png", "times.png", "report.md"]
    rows = list(csv.DictReader((out / "actions.csv").open()))
    assert [(r["participant"], r["action"], r["ok"]) for r in rows] == [
        ("P01", "teach", "True"), ("P01", "bring", "True"), ("P01", "bring", "True"), ("P01", "surprise", "True"),
        ("P01", "accept", "True"), ("P02", "bring", "False"), ("P02", "surprise", "True"), ("P02", "reject", "True"),
        ("P02", "surprise-bring", "True")]  # one row per action: no session or page events
    assert rows[2]["pe"] == "1" and rows[2]["ge"] == "1" and rows[2]["me"] == "0" and rows[1]["record"].endswith(".mcap")
    people = {p["participant"]: p for p in csv.DictReader((out / "participants.csv").open())}
    assert people["P01"]["setups"] == "2" and people["P01"]["correct"] == "1" and people["P01"]["accuracy"] == "0.5"
    assert (people["P01"]["pe"], people["P01"]["ge"], people["P01"]["accepted"]) == ("1", "1", "1")
    assert (people["P02"]["rejected"], people["P02"]["refused"], people["P02"]["conditions"]) == ("1", "1", "B")
    for png in ("accuracy.png", "errors.png", "times.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"]({png})" in (out / "report.md").read_text()
    md = (out / "report.md").read_text()
    assert "(actions.csv)" in md and "(participants.csv)" in md and "| P02 | B |" in md


@pytest.mark.parametrize("content, message", [
    ("not json\n", "line 1: not JSON"),
    ('{"time": "2026-01-01T00:00:00+00:00"}\n', "line 1: a study log line needs"),
    ('{"time": "yesterday", "finished": "x", "action": "bring", "inputs": {}, "outcome": {}}\n', "not an ISO 8601 time"),
])
def test_study_report_bad_input(run, tmp_path, content, message):
    log = tmp_path / "gui_log.jsonl"
    good = json.dumps({"time": "2026-01-01T00:00:00+00:00", "finished": "2026-01-01T00:00:01+00:00",
                       "action": "teach", "inputs": {}, "outcome": {"ok": True}})
    log.write_text(good + "\n" + content)
    result = run("study", "report", log, "--out", tmp_path / "out", code=2)
    assert message.replace("line 1", "line 2") in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    assert "No such file" in run("study", "report", tmp_path / "missing.jsonl", "--out", tmp_path / "out", code=2).stderr
    assert "is a directory" in run("study", "report", tmp_path, "--out", tmp_path / "out", code=2).stderr


# -- the string table -----------------------------------------------------------------------------------
def _table() -> dict:
    return json.loads((STATIC / "strings.en.json").read_text())


def _js_literals(text: str) -> list[str]:
    text = re.sub(r"^\s*//.*$", "", text, flags=re.M)  # comments are not shown
    return [m.group(2) for m in re.finditer(r"([\"'])((?:\\.|(?!\1).)*)\1", text)]


# the script's literals that are not words for people: ids, selectors, headers, event and field names
TECHNICAL = re.compile(r"^[a-z0-9_\-#/:.;,=\[\]\"* ()+]*$|^(Content-Type|X-Breakfast-(Token|Page|Seq)|POST)$")
SELECTORS = {"#items input:checked", "meta[name=\"breakfast-token\"]", "meta[name=\"breakfast-page\"]",
             "button[data-robot]", "px sans-serif", " ", ", ", "use strict"}


def test_no_string_in_the_script_bypasses_the_table():
    table = _table()
    js = (STATIC / "app.js").read_text()
    used = set(re.findall(r"\bT\(\s*\"([a-z0-9_]+)\"", js))
    for a, b in re.findall(r"\?\s*\"([a-z0-9_]+)\"\s*:\s*\"([a-z0-9_]+)\"", js):
        used |= {a, b}
    for lit in _js_literals(js):
        if lit in table or lit in SELECTORS:
            continue
        assert TECHNICAL.match(lit) and not re.search(r"[A-Za-z]{2,} [A-Za-z]{2,}", lit), (
            f"app.js shows {lit!r} without the string table (strings.en.json)")
    missing = sorted(k for k in used if k not in table)
    assert not missing, f"keys used in app.js but not in strings.en.json: {missing}"
    html = (STATIC / "index.html").read_text()
    in_html = set(re.findall(r"\{\{t:([a-z0-9_]+)\}\}", html))
    assert not sorted(in_html - set(table))
    unused = sorted(set(table) - used - in_html - {"lang"} - {k for k in table if f'"{k}"' in js})
    assert not unused, f"strings no page uses: {unused}"
    assert all(isinstance(v, str) and v.strip() for v in table.values()) and table["lang"] == "en"


class _Texts(HTMLParser):
    SHOWN_ATTRS = ("alt", "title", "aria-label", "placeholder", "value")

    def __init__(self):
        super().__init__()
        self.bad: list[str] = []
        self._skip = 0

    def handle_starttag(self, tag, attrs):
        if tag in ("script", "style"):
            self._skip += 1
        for k, v in attrs:
            if k in self.SHOWN_ATTRS and v and re.search(r"[A-Za-z]", re.sub(r"\{\{[^}]*\}\}", "", v)):
                self.bad.append(f"<{tag} {k}={v!r}>")

    def handle_endtag(self, tag):
        if tag in ("script", "style"):
            self._skip -= 1

    def handle_data(self, data):
        if not self._skip and re.search(r"[A-Za-z]", re.sub(r"\{\{t:[a-z0-9_]+\}\}", "", data)):
            self.bad.append(data.strip())


def test_no_string_in_the_page_bypasses_the_table():
    p = _Texts()
    p.feed((STATIC / "index.html").read_text())
    assert not p.bad, f"index.html words outside the string table: {p.bad}"
    assert '<html lang="{{LANG}}">' in (STATIC / "index.html").read_text()


def test_a_translation_over_the_english(tmp_path, run):
    from breakfast_cli.gui.server import STATIC as served
    from breakfast_cli.gui.strings import fill_page, load_strings

    de = tmp_path / "de.json"
    de.write_text(json.dumps({"lang": "de", "teach": "Beibringen", "title": "Frühstücksroboter </script>"}))
    page = fill_page((served / "index.html").read_text(), load_strings(de))
    assert '<html lang="de">' in page and ">Beibringen</button>" in page and ">Bring</button>" in page
    assert "Frühstücksroboter &lt;/script&gt;" in page and "<\\/script>" in page  # never closes its own block
    de.write_text(json.dumps({"teech": "x"}))
    assert "unknown key 'teech' (did you mean 'teach'?)" in run("gui", "--strings", de, code=2).stderr


# -- the surprise in food words ---------------------------------------------------------------------------
def test_the_surprise_told_in_the_users_words():
    from breakfast_cli.creativity.create import Surprise
    from breakfast_cli.creativity.repair import Addition
    from breakfast_cli.gui.actions import story
    from breakfast_cli.memory.episodic import Breakfast

    memory = [Breakfast("toast", ("bread", "butter", "knife")), Breakfast("cereal-bowl", ("cereal", "milk", "bowl", "spoon"))]
    s = Surprise(("bread", "jam", "knife", "plate"), ("bread", "jam"), (Addition("knife", "jam", "r"), Addition("plate", "jam", "r")), 1)
    parts = story(s, memory)
    assert parts[0] == {"kind": "like", "breakfast": "toast", "added": ["jam", "plate"], "dropped": ["butter"]}
    assert parts[1] == {"kind": "needs", "food": "jam", "added": ["knife", "plate"]}
    plain = story(Surprise(("cereal", "milk", "bowl", "spoon", "banana"), ("cereal",), (), 1), memory)
    assert plain[-1] == {"kind": "valid"} and plain[0]["added"] == ["banana"] and plain[0]["dropped"] == []


# -- options --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("args, message", [
    (["--participant", "P 01"], "--participant must be 1 to 64 letters"),
    (["--participant", "../x"], "--participant must be"),
    (["--condition", "x" * 65], "--condition must be"),
    (["--record", "replays"], "--record needs --sim"),
])
def test_study_options_refused(run, args, message):
    assert message in run("gui", *args, code=2).stderr


def test_a_tablet_gets_an_address_it_can_open(monkeypatch):
    from breakfast_cli.command_line.commands import gui_cmds

    monkeypatch.setattr(gui_cmds, "lan_addresses", lambda: ["192.168.1.20"])
    assert gui_cmds.page_urls("0.0.0.0", 8765, "tok") == ["http://192.168.1.20:8765/?token=tok",
                                                         "http://127.0.0.1:8765/?token=tok"]
    assert gui_cmds.page_urls("127.0.0.1", 80, None) == ["http://127.0.0.1:80/"]
    monkeypatch.setattr(gui_cmds, "lan_addresses", lambda: [])  # no network: this machine's own address only
    assert gui_cmds.page_urls("0.0.0.0", 1, None) == ["http://127.0.0.1:1/"]


# -- what a late page is sent -------------------------------------------------------------------------------
def test_a_late_page_gets_the_state_and_the_runs_last_pictures_in_order():
    import asyncio

    from breakfast_cli.gui.live import Channel

    async def scenario():
        channel = Channel()
        channel.bind(asyncio.get_running_loop())
        channel.publish("state", {"n": 1})
        channel.publish("frame", {"i": 1})
        channel.publish("job", {"state": "running"})
        channel.publish("state", {"n": 2})  # newer: replayed last, after the job it follows
        await asyncio.sleep(0)
        got = []
        late = channel.subscribe()
        for _ in range(3):
            got.append((await late.__anext__()).split("\n")[:2])
        channel.reset()  # a new robot job: the old pictures go, the state stays
        await asyncio.sleep(0)
        after = channel.subscribe()
        first = (await after.__anext__()).split("\n")[:2]
        await late.aclose()
        await after.aclose()
        return got, first, len(channel._last)

    got, first, kept = asyncio.run(scenario())
    assert got == [["event: frame", 'data: {"i":1}'], ["event: job", 'data: {"state":"running"}'],
                   ["event: state", 'data: {"n":2}']]
    assert first == ["event: state", 'data: {"n":2}'] and kept == 1


def test_a_refused_request_is_not_every_pages_news():
    from breakfast_cli.gui.board import Board

    board = Board()
    board.told(3, "bring", {}, 200, {"breakfast": "toast", "objects": []})
    board.told(4, "bring", {}, 409, {"error": "the robot is busy"})
    board.told(5, "teach", {}, 200, {"name": "x", "views": [{"jpeg": "a"}, {"jpeg": "b"}, {"jpeg": "c"}]})
    snap = board.snapshot(None, {"breakfasts": []}, {}, {"pending": []}, jobs=5)
    assert snap["last"]["seq"] == 5 and snap["last_run"]["seq"] == 3 and snap["seq"] == 5
    assert snap["last"]["doc"]["views"] == [{"jpeg": "b"}]  # one view of what was taught, not all
    assert snap["surprise"] is None and snap["jobs"] == 5
