"""`breakfast gui` in a real headless Chromium against a real server process on 127.0.0.1."""

from __future__ import annotations

import json
import subprocess
import sys
import urllib.error
import urllib.request

import pytest

from gui_support import browser_or_skip, chromium, gui_server

WAIT = 60


def _wait(driver, condition, timeout=WAIT):
    from selenium.webdriver.support.ui import WebDriverWait

    return WebDriverWait(driver, timeout, poll_frequency=0.1).until(condition)


def _message(driver, contains: str, timeout=WAIT):
    from selenium.webdriver.common.by import By

    _wait(driver, lambda d: contains in d.find_element(By.ID, "message").text, timeout)
    return driver.find_element(By.ID, "message").text


def _open(driver, url):
    driver.get(url)
    _wait(driver, lambda d: d.execute_script("return document.body.dataset.ready") == "1")


def _log(home, everything=False) -> list[dict]:
    """The study log's lines (the actions only, unless ``everything``: session and page events too)."""
    lines = [json.loads(line) for line in (home / "gui_log.jsonl").read_text().splitlines()]
    return lines if everything else [e for e in lines if e["action"] not in ("session-start", "session-end", "page-load")]


def _pick(driver, *items):
    """Open the picker (collapsed outside Teach) and tick ITEMS."""
    from selenium.webdriver.common.by import By

    if not driver.execute_script("return document.getElementById('picker').open"):
        driver.find_element(By.ID, "picker-summary").click()
    for item in items:
        driver.find_element(By.CSS_SELECTOR, f"#items input[value={item}]").click()


def _request(url, method="GET", body=None, headers=None):
    req = urllib.request.Request(url, method=method, data=None if body is None else json.dumps(body).encode(),
                                 headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read(), dict(r.headers)
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read(), dict(exc.headers)


@pytest.mark.slow
def test_gui_without_the_simulation(run, home, tmp_path):
    """Teach with pictures, Bring by name and least eaten, a misspelt item, Surprise -> Accept,
    Surprise -> Reject (never offered again), a confirmed Forget; the study log holds them all."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    browser_or_skip()
    run("teach", "--from-file", "paper-7")
    with gui_server(home, "--no-sim", "--seed", "0") as (url, _), chromium(tmp_path) as d:
        _open(d, url)
        assert d.find_element(By.CSS_SELECTOR, "label[for=name]").text == "Breakfast name"
        # Teach: the name, three pictures (one by keyboard), the button by keyboard
        d.find_element(By.ID, "name").send_keys("toast")
        assert not d.find_element(By.CSS_SELECTOR, "#items input[value=bread]").is_displayed()  # collapsed outside Teach
        _pick(d, "bread", "butter")
        d.find_element(By.CSS_SELECTOR, "#items input[value=knife]").send_keys(Keys.SPACE)
        img = d.find_element(By.CSS_SELECTOR, "label.item img[src*='bread']")
        _wait(d, lambda _: d.execute_script("return arguments[0].naturalWidth", img) > 0)
        d.find_element(By.ID, "teach").send_keys(Keys.ENTER)
        assert "Taught 'toast': bread, butter, knife" in _message(d, "Taught")
        _wait(d, lambda _: "toast" in d.find_element(By.ID, "memory").text)
        assert run.json("memory", "show", "toast")["items"] == ["bread", "butter", "knife"]

        # a misspelt item: the CLI's own message, in the page
        d.find_element(By.ID, "name").clear()
        d.find_element(By.ID, "name").send_keys("typo")
        _pick(d)
        d.find_element(By.ID, "typed").send_keys("bread, mlik")
        d.find_element(By.ID, "teach").click()
        assert "unknown object 'mlik' (did you mean 'milk'?)" in _message(d, "did you mean")
        assert "typo" not in [b["name"] for b in run.json("memory", "list")]

        # Bring by name: no simulation, the task plan at once
        d.find_element(By.ID, "name").clear()
        d.find_element(By.ID, "name").send_keys("toast")
        d.find_element(By.ID, "bring").click()
        _message(d, "Planned 'toast'")
        plan = d.find_element(By.ID, "plan").text
        assert "bread" in plan and "knife" in plan
        # Bring with an empty name: the least eaten of the last k days
        d.find_element(By.ID, "name").clear()
        d.find_element(By.ID, "bring").click()
        _message(d, "for day 2")
        assert "least often" in d.find_element(By.ID, "result").text
        _wait(d, lambda _: "toast" in d.find_element(By.ID, "stm").text)
        stm = run.json("stm", "show")
        assert [x["reason"] for x in stm["window"]] == ["requested", "least-eaten"]
        assert stm["window"][1]["breakfast"] != "toast"  # toast was just eaten; others were not

        # Surprise me, then Accept with a name
        d.find_element(By.ID, "surprise").click()
        _wait(d, lambda _: d.find_element(By.ID, "surprise-panel").is_displayed())
        first = d.find_element(By.ID, "surprise-items").text.split(", ")
        assert d.find_elements(By.CSS_SELECTOR, "#surprise-why li")
        d.find_element(By.ID, "surprise-name").send_keys("robot-idea")
        d.find_element(By.ID, "surprise-accept").click()
        _message(d, "Kept as 'robot-idea'")
        kept = run.json("memory", "show", "robot-idea")
        assert kept["items"] == first and kept["origin"] == "surprise"

        # Surprise me, then Reject: with the same seed, the same set would come back if it could
        d.find_element(By.ID, "surprise").click()
        _wait(d, lambda _: d.find_element(By.ID, "surprise-panel").is_displayed())
        second = d.find_element(By.ID, "surprise-items").text.split(", ")
        assert second != first  # accepted: in memory now, so no surprise
        d.find_element(By.ID, "surprise-reject").click()
        _message(d, "will not be proposed again")
        assert run.json("memory", "rejected")[0]["items"] == second
        d.find_element(By.ID, "surprise").click()
        _message(d, "Here is a new breakfast")
        third = d.find_element(By.ID, "surprise-items").text.split(", ")
        assert third != second and third != first

        # Forget, confirmed in a dialog
        row = [r for r in d.find_elements(By.CSS_SELECTOR, "#memory tbody tr") if r.text.startswith("toast")][0]
        row.find_element(By.TAG_NAME, "button").click()
        _wait(d, lambda _: d.find_element(By.ID, "confirm").is_displayed())
        d.find_element(By.ID, "confirm-yes").click()
        _message(d, "Forgot 'toast'")
        assert "toast" not in [b["name"] for b in run.json("memory", "list")]

    log = _log(home)
    assert [(e["action"], e["outcome"]["ok"]) for e in log] == [
        ("teach", True), ("teach", False), ("bring", True), ("bring", True), ("surprise", True), ("accept", True),
        ("surprise", True), ("reject", True), ("surprise", True), ("forget", True)]
    assert log[0]["inputs"] == {"name": "toast", "items": ["bread", "butter", "knife"]}
    assert "did you mean 'milk'" in log[1]["outcome"]["error"]
    assert log[3]["outcome"]["reason"] == "least-eaten" and log[5]["outcome"]["name"] == "robot-idea"
    assert log[7]["outcome"]["items"] == second
    for e in log:
        assert {"time", "finished", "action", "inputs", "outcome"} <= set(e) and e["time"] <= e["finished"]


@pytest.mark.slow
def test_gui_with_the_robot(run, home, tmp_path):
    """--sim: Teach by placing (the robot looks), Bring one object live (frames, boxes, step,
    progress, outcome, the dining table), and a second Bring meanwhile gets 'busy'."""
    from selenium.webdriver.common.by import By

    browser_or_skip()
    with gui_server(home, "--sim") as (url, _), chromium(tmp_path) as d:
        _open(d, url)
        d.find_element(By.ID, "name").send_keys("fruit")
        _pick(d, "apple")
        d.find_element(By.ID, "teach").click()
        text = _message(d, "Taught 'fruit'")
        taught = run.json("memory", "show", "fruit")
        assert taught["source"] == "sim" and f"the robot saw {', '.join(taught['items'])}" in text
        assert d.find_element(By.ID, "head").get_attribute("src").startswith("data:image/jpeg")
        assert d.execute_script("return window.breakfastLive.frames") >= 1  # Teach showed the robot's look live

        d.find_element(By.ID, "name").clear()
        d.find_element(By.ID, "bring").click()  # the empty name: the least eaten, the only one
        _wait(d, lambda _: d.execute_script("return document.body.dataset.job") == "running")
        # the STM's choice is named as the run starts, and every control that needs the robot is off, saying why
        _wait(d, lambda _: "bringing 'fruit'" in d.find_element(By.ID, "robot-state").text)
        for button in ("teach", "bring", "surprise"):
            assert not d.find_element(By.ID, button).is_enabled()
        assert "fruit" in d.find_element(By.ID, "busy-why").text
        # a second page opened mid-run: the same job, the same disabled buttons, the live view
        first = d.current_window_handle
        d.switch_to.new_window("tab")
        _open(d, url)
        second = d.current_window_handle
        assert "bringing 'fruit'" in d.find_element(By.ID, "robot-state").text
        assert not d.find_element(By.ID, "bring").is_enabled() and d.find_element(By.ID, "busy-why").is_displayed()
        # a request sent anyway (a script, a stale page): refused, its own news only
        origin = url.rstrip("/")
        status, body, _ = _request(url + "api/bring", "POST", {"name": "fruit"},
                                   {"Content-Type": "application/json", "Origin": origin})
        assert status == 409 and "the robot is busy" in json.loads(body)["error"]
        # a CLI command on the same store meanwhile waits for the store's lock, then works
        cli = subprocess.Popen([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "toast",
                                "--items", "bread,butter"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # the second page gets the outcome too: the message, the objects' table, the recent day
        _message(d, "The robot is done")
        assert "busy" not in d.find_element(By.ID, "message").text
        _wait(d, lambda _: d.find_element(By.ID, "bring").is_enabled())
        for item in taught["items"]:
            assert item in d.find_element(By.ID, "outcome").text
        _wait(d, lambda _: "fruit" in d.find_element(By.ID, "stm").text)
        d.switch_to.window(first)

        _message(d, "The robot is done")
        live = d.execute_script("return window.breakfastLive")
        assert live["frames"] >= 1 and live["rooms"] >= 2 and live["steps"]
        assert any(p[0] < p[1] for p in live["progress"]) and live["progress"][-1] == [len(taught["items"])] * 2
        assert set(live["labels"]) & set(taught["items"])  # the robot's detector boxed what it fetched
        outcome = d.find_element(By.ID, "outcome").text
        for item in taught["items"]:
            assert item in outcome
        assert "PE" in outcome and "GE" in outcome
        _wait(d, lambda _: d.find_element(By.ID, "table-figure").is_displayed())
        day = run.json("stm", "show")["window"][0]
        assert day["breakfast"] == "fruit" and day["reason"] == "least-eaten"
        out, err = cli.communicate(timeout=120)
        assert cli.returncode == 0, err
        assert [b["name"] for b in run.json("memory", "list")] == ["fruit", "toast"]
        # a page opened after the run shows its outcome and the dining table
        d.switch_to.window(second)
        d.close()
        d.switch_to.window(first)
        d.switch_to.new_window("tab")
        _open(d, url)
        _message(d, "The robot is done: fruit")
        assert "fruit" in d.find_element(By.ID, "result").text and d.find_element(By.ID, "outcome").text
        _wait(d, lambda _: d.find_element(By.ID, "table-figure").is_displayed())

    log = _log(home)  # in request order: the refused Bring after the one it met
    assert [(e["action"], e["outcome"]["status"]) for e in log] == [("teach", 200), ("bring", 200), ("bring", 409)]
    assert "the robot is busy" in log[2]["outcome"]["error"]
    assert {o["item"] for o in log[1]["outcome"]["objects"]} == set(taught["items"])
    assert [e["seq"] for e in _log(home, everything=True)] == list(range(1, len(_log(home, everything=True)) + 1))


def test_gui_token_and_origin(run, home):
    """With a token every request needs it; a change needs it in the header and the page's Origin."""
    run("teach", "--from-file", "paper-7")
    token = "t0k3n-for-the-study-0123456789"
    with gui_server(home, "--token", token) as (url, _):
        assert url.endswith(f"?token={token}")
        base = url.split("?")[0]
        origin = base.rstrip("/")
        status, _, _ = _request(base)
        assert status == 401
        status, body, headers = _request(url)
        assert status == 200 and f'content="{token}"' in body.decode()
        assert "SameSite=Strict" in headers.get("set-cookie", "") and "default-src 'self'" in headers["content-security-policy"]
        assert _request(base + "api/memory")[0] == 401
        assert _request(base + f"api/memory?token={token}x")[0] == 401
        teach = {"name": "toast", "items": ["bread", "butter"]}
        json_h = {"Content-Type": "application/json", "Origin": origin}
        # the token in the query or a cookie is not enough for a change; a foreign Origin never is
        assert _request(base + f"api/teach?token={token}", "POST", teach, json_h)[0] == 401
        assert _request(base + "api/teach", "POST", teach, {**json_h, "Cookie": f"breakfast_token={token}"})[0] == 401
        assert _request(base + "api/teach", "POST", teach,
                        {**json_h, "X-Breakfast-Token": token, "Origin": "http://evil.example"})[0] == 403
        assert _request(base + "api/teach", "POST", teach,
                        {"Content-Type": "text/plain", "Origin": origin, "X-Breakfast-Token": token})[0] == 415
        big = {"name": "x" * 20000, "items": []}
        assert _request(base + "api/teach", "POST", big, {**json_h, "X-Breakfast-Token": token})[0] == 413
        assert "toast" not in [b["name"] for b in run.json("memory", "list")]
        status, body, _ = _request(base + "api/teach", "POST", teach, {**json_h, "X-Breakfast-Token": token})
        assert status == 200 and json.loads(body)["items"] == ["bread", "butter"]
    assert [e["action"] for e in _log(home)] == ["teach"]  # refused requests never reached an action


@pytest.mark.slow
def test_gui_page_with_a_token(run, home, tmp_path):
    """The page opened from the printed URL works with its token: the cookie for reading and
    events, the header for changes."""
    from selenium.webdriver.common.by import By

    browser_or_skip()
    token = "another-study-token-0123456789"
    with gui_server(home, "--token", token) as (url, _), chromium(tmp_path) as d:
        _open(d, url)
        d.find_element(By.ID, "name").send_keys("toast")
        _pick(d, "bread")
        d.find_element(By.ID, "teach").click()
        _message(d, "Taught 'toast': bread")
        _wait(d, lambda _: "toast" in d.find_element(By.ID, "memory").text)
    assert run.json("memory", "show", "toast")["items"] == ["bread"]


def test_gui_loopback_host_check(run, home):
    """On 127.0.0.1 without a token, a Host naming another site is refused (DNS rebinding)."""
    with gui_server(home, "--json") as (url, proc):
        doc = proc.started
        assert doc["host"] == "127.0.0.1" and url == f"http://127.0.0.1:{doc['port']}/" and doc["sim"] is False
        assert _request(url)[0] == 200
        assert _request(url + "api/status", headers={"Host": "evil.example:80"})[0] == 421


@pytest.mark.parametrize("args, message", [
    (["--host", "not-an-address"], "--host must be an IP address"),
    (["--port", "70000"], "--port must be from 0"),
    (["--token", "short"], "--token must be 16 to 256 characters"),
    (["--robot", "android"], "unknown robot 'android'"),
    (["--household", "castle"], "castle"),
])
def test_gui_bad_options(run, args, message):
    result = run("gui", *args, code=2)
    assert message in result.stderr


def test_gui_without_its_extra(run, monkeypatch):
    """Without Starlette and uvicorn: one line naming the extra, before anything is bound."""
    import sys

    monkeypatch.setitem(sys.modules, "starlette", None)  # `import starlette` raises ImportError
    result = run("gui", code=2)
    assert "pip install 'breakfast-cli[gui]'" in result.stderr


@pytest.mark.slow
def test_the_page_changes_no_run():
    """The page's observer and detection tap watch a run; the same seed ends the same with them."""
    import asyncio
    import threading
    import time

    from breakfast_cli.gui.live import Channel, LiveView, tap_detections
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    loop = asyncio.new_event_loop()
    channel = Channel()
    channel.bind(loop)
    events: list[str] = []

    async def page():
        async for text in channel.subscribe():
            events.append(text.split("\n", 1)[0])

    thread = threading.Thread(target=loop.run_forever, daemon=True)
    thread.start()
    reader = asyncio.run_coroutine_threadsafe(page(), loop)
    try:
        plain = run_setup(["apple"], seed=3, catalog=catalog, scene=scene, detect=detect).to_json()
        view = LiveView(channel, ["apple"])
        watched = run_setup(["apple"], seed=3, catalog=catalog, scene=scene, detect=tap_detections(detect, channel),
                            observers=[view]).to_json()
        for _ in range(100):  # the page's loop drains what the run published
            if "event: table" in events:
                break
            time.sleep(0.05)
    finally:
        loop.call_soon_threadsafe(reader.cancel)
        time.sleep(0.1)
        loop.call_soon_threadsafe(loop.stop)
        thread.join(5)
    for doc in (plain, watched):
        doc.pop("wall_seconds")
        doc.pop("timing")  # wall and CPU seconds
    assert watched == plain
    assert view.frames >= 1 and view.done == ["apple"]
    for kind in ("frame", "detections", "room", "step", "progress", "table"):
        assert f"event: {kind}" in events


SIZES = [(1280, 800), (1024, 768), (800, 600)]  # a laptop, a tablet in landscape, a small window


def _on_screen(driver, css: str) -> dict:
    """Where an element is in the window (the visible viewport, without scrolling)."""
    return driver.execute_script(
        "const e = document.querySelector(arguments[0]); const r = e.getBoundingClientRect();"
        "return {top: r.top, bottom: r.bottom, left: r.left, right: r.right, w: innerWidth, h: innerHeight,"
        "        scrolled: scrollY};", css)


def _assert_in_view(driver, size, *selectors):
    for css in selectors:
        r = _on_screen(driver, css)
        assert r["scrolled"] == 0, f"{size}: the page was scrolled"
        assert r["top"] >= 0 and r["bottom"] <= r["h"] + 1 and r["left"] >= 0 and r["right"] <= r["w"] + 1, (
            f"{size}: {css} at {r} is not on screen")


@pytest.mark.slow
def test_gui_study_session_with_the_robot(run, home, tmp_path):
    """--participant/--condition/--record: a Bring at 1280x800, 1024x768 and 800x600 keeps the
    camera, the step, the progress and (at the end) the outcome on screen without scrolling; the
    replay is one MCAP named by participant, session and action, linked from its log line,
    and every line carries the session's fields."""
    from selenium.webdriver.common.by import By

    browser_or_skip()
    import mcap  # noqa: F401  (the record extra: make install has it; a missing one fails, as the suite does)
    run("teach", "fruit", "--items", "apple,bowl")
    replays = tmp_path / "replays"
    args = ("--sim", "--participant", "P07", "--condition", "robot-first", "--record", replays, "--seed", "2", "--json")
    with gui_server(home, *args) as (url, proc), chromium(tmp_path, size=SIZES[0]) as d:
        session = proc.started["session"]
        assert proc.started["participant"] == "P07" and "P07" in session
        _open(d, url)
        assert not d.find_element(By.ID, "items").is_displayed()  # the picker is collapsed outside Teach
        d.find_element(By.ID, "bring").click()
        _wait(d, lambda _: d.execute_script("return window.breakfastLive.frames") >= 1)
        for w, h in SIZES:  # while the robot works
            d.set_window_size(w, h)
            _wait(d, lambda _: d.execute_script("return innerWidth") <= w)
            _assert_in_view(d, (w, h), ".camera", "#step", "#progress", "#busy-why", "#bring")
        _message(d, "The robot is done", timeout=600)
        for w, h in SIZES:  # and its outcome: the table's head and first object
            d.set_window_size(w, h)
            _wait(d, lambda _: d.execute_script("return innerWidth") <= w)
            _assert_in_view(d, (w, h), ".camera", "#step", "#progress", "#outcome tr:nth-child(2)")
        assert d.find_element(By.ID, "bring").is_enabled()

    files = sorted(p.name for p in replays.iterdir())
    assert files == [f"P07_{session}_003-bring.mcap"], files  # seq 1: session start, 2: the page load
    lines = _log(home, everything=True)
    assert [e["action"] for e in lines] == ["session-start", "page-load", "bring", "session-end"]
    bring = lines[2]
    assert bring["outcome"]["record"]["path"] == str(replays / files[0]) and bring["page"] == 1
    for e in lines:
        assert (e["participant"], e["session"], e["condition"], e["seed"], e["robot"], e["sim"]) == (
            "P07", session, "robot-first", 2, "realistic", True)
        assert e["version"] and "household" in e and e["robot_seed"] == 0
    info = run.json("record", "info", replays / files[0])
    assert info["outcome"]["correct"] == bring["outcome"]["correct"]


def _participant(run, home, tmp_path, participant: str, condition: str, accept: bool, size):
    """One participant's session, in the browser: teach, bring, a surprise accepted or rejected."""
    from selenium.webdriver.common.by import By

    run("--home", home, "teach", "--from-file", "paper-7")
    with gui_server(home, "--no-sim", "--seed", "1", "--participant", participant, "--condition", condition) as (url, _), \
            chromium(tmp_path / participant, size=size) as d:
        _open(d, url)
        d.find_element(By.ID, "name").send_keys("toast")
        _pick(d, "bread", "butter", "knife")
        d.find_element(By.ID, "teach").click()
        _message(d, "Taught 'toast'")
        d.find_element(By.ID, "name").clear()
        d.find_element(By.ID, "bring").click()
        _message(d, "Planned")
        d.find_element(By.ID, "surprise").click()
        _message(d, "Here is a new breakfast")
        # the proposal is in view, with why, in the participant's words
        assert d.find_elements(By.CSS_SELECTOR, "#surprise-why li")
        assert "thresholded" not in d.find_element(By.ID, "surprise-why").text
        for css in ("#surprise-items", "#surprise-why"):
            r = _on_screen(d, css)
            assert 0 <= r["top"] and r["bottom"] <= r["h"] + 1, (size, css, r)  # + 1: scrolling lands on sub-pixels
        assert d.switch_to.active_element.get_attribute("id") == "surprise-heading"
        d.find_element(By.ID, "surprise-accept" if accept else "surprise-reject").click()
        _message(d, "Kept as" if accept else "will not be proposed again")
    return home / "gui_log.jsonl"


@pytest.mark.slow
def test_three_participants_and_their_report(run, tmp_path):
    """Three participants one after another, each in their own store, then `study report`."""
    browser_or_skip()
    logs = [_participant(run, tmp_path / p, tmp_path, p, c, a, size)  # each at one of the three sizes
            for (p, c, a), size in zip((("P01", "A", True), ("P02", "B", False), ("P03", "A", True)), SIZES)]
    out = tmp_path / "report"
    doc = run.json("study", "report", *logs, "--out", out)
    people = {p["participant"]: p for p in doc["participants"]}
    assert sorted(people) == ["P01", "P02", "P03"]
    assert [(people[p]["taught"], people[p]["brings"], people[p]["surprises"], people[p]["accepted"],
             people[p]["rejected"]) for p in ("P01", "P02", "P03")] == [(1, 1, 1, 1, 0), (1, 1, 1, 0, 1), (1, 1, 1, 1, 0)]
    assert doc["actions"] == 12 and people["P02"]["conditions"] == "B"
    md = (out / "report.md").read_text()
    assert "P01" in md and "P03" in md and "(accuracy.png)" in md
