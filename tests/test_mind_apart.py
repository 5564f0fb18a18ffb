"""The world runs in a driver process of its own; the mind's process holds nothing of it.

After a real setup through run_setup (the Python entry) and through `serve --sim` (the
command), the calling process, which is the mind's, has never imported breakfast_cli.world:
the household, the Hardware, the truth log, the scorer and the room camera were all in the
driver.  The same seed gives the same outcome as with both sides in one process, and the
driver goes away with the mind's socket, whatever the mind did.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip("pybullet")

WORLD_MODULES = "[m for m in sys.modules if m == 'breakfast_cli.world' or m.startswith('breakfast_cli.world.')]"
# every object alive in the process whose class is the world's (a Hardware, a World, a body): none
# may exist in the mind's process, however it was imported or its module hidden after
WORLD_OBJECTS = ("sorted({type(o).__module__ + '.' + type(o).__name__ for o in __import__('gc').get_objects() "
                 "if str(getattr(type(o), '__module__', '')).startswith('breakfast_cli.world')})")
# every house.scene.Scene alive in the process that was not made from a site (the mind's house
# is a Scene built from its site's marks, source "site:..."; a scene file's is the world's truth)
SCENES_HELD = ("[str(o.source) for o in __import__('gc').get_objects() if type(o).__name__ == 'Scene' "
               "and type(o).__module__ == 'breakfast_cli.house.scene' and not str(o.source).startswith('site:')]")


def _python(code: str, tmp_path, timeout: float = 600):
    from breakfast_cli.base.numerics import pinned_env

    env = {**pinned_env(), "BREAKFAST_HOME": str(tmp_path / "home")}
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, env=env,
                         timeout=timeout, cwd=tmp_path)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_run_setup_leaves_the_mind_without_the_world(tmp_path):
    doc = _python(f"""
        import json, sys
        from breakfast_cli.sessions.episode import run_setup
        r = run_setup(["milk", "cup"], seed=3)
        print(json.dumps({{"world": {WORLD_MODULES}, "scenes": {SCENES_HELD}, "objects": {WORLD_OBJECTS},
                          "outcome": r.to_json()}}))
    """, tmp_path)
    assert doc["world"] == [] and doc["scenes"] == [] and doc["objects"] == []
    out = doc["outcome"]
    assert [o["item"] for o in out["objects"]] == ["milk", "cup"]
    # scored world-side, and the two processes' CPU seconds both counted
    timing = out["timing"]
    assert timing["world_cpu_seconds"] > 0 and timing["mind_cpu_seconds"] > 0
    assert timing["cpu_seconds"] == pytest.approx(timing["world_cpu_seconds"] + timing["mind_cpu_seconds"], abs=0.02)
    assert timing["round_trips"] > 100
    assert "localisation_error_m" in out["robot"]


@pytest.mark.slow
def test_serve_sim_command_never_imports_the_world(tmp_path):
    env = {**os.environ, "BREAKFAST_HOME": str(tmp_path / "home")}
    subprocess.run([sys.executable, "-m", "breakfast_cli", "teach", "quick", "--items", "milk"], check=True, env=env,
                   capture_output=True)
    doc = _python(f"""
        import json, sys, io, contextlib
        from breakfast_cli.command_line.entry import main
        sys.argv = ["breakfast", "serve", "quick", "--sim", "--json", "--seed", "1"]
        buf = io.StringIO()
        try:
            with contextlib.redirect_stdout(buf):
                main()
        except SystemExit as e:
            code = e.code
        print(json.dumps({{"world": {WORLD_MODULES}, "code": code, "out": json.loads(buf.getvalue())}}))
    """, tmp_path)
    assert doc["code"] in (0, None)
    assert doc["world"] == []
    assert doc["out"]["objects"][0]["item"] == "milk" and "world_cpu_seconds" in doc["out"]["timing"]


@pytest.mark.slow
def test_teaching_and_calibration_leave_the_mind_without_the_world(tmp_path):
    """Table I's teaching look and `calibrate --sim`, each a real run with the world in its driver:
    the mind's process never imported the world and holds no scene file's Scene."""
    doc = _python(f"""
        import json, sys
        from breakfast_cli.house.catalog import load_catalog
        from breakfast_cli.sessions.calibration import run_calibration
        from breakfast_cli.sessions.teaching import see_sim_placement

        catalog = load_catalog()
        taught = see_sim_placement(None, catalog, ["milk", "cup"], seed=0)
        after_teach = {{"world": {WORLD_MODULES}, "scenes": {SCENES_HELD}}}
        report = run_calibration(None, catalog, robot_seed=0, seed=0, poses=4)
        print(json.dumps({{"teach": after_teach, "placed": taught.placed, "seen": taught.seen,
                          "world": {WORLD_MODULES}, "scenes": {SCENES_HELD}, "corners": report.result.corners_found,
                          "before": report.before, "after": report.after}}))
    """, tmp_path)
    assert doc["teach"] == {"world": [], "scenes": []}
    assert doc["world"] == [] and doc["scenes"] == []
    assert doc["placed"] == ["milk", "cup"] and set(doc["seen"]) & {"milk", "cup"}  # it saw what was set out
    # the world judged the calibration at the robot's stamps: its mount error, found and mostly gone
    assert doc["corners"] >= 3 and doc["before"]["position_mm"] > 2.0
    assert doc["after"]["position_mm"] < doc["before"]["position_mm"] / 2


@pytest.mark.slow
def test_the_pages_live_view_gets_the_worlds_room_feed_over_the_pipe(tmp_path):
    """The GUI's live view with the world apart: the head frames, steps and progress come from
    the mind's own port, the room view and the final table from the world's driver over a
    second socket; the mind's process never imported the world, and the run is the same."""
    doc = _python(f"""
        import asyncio, json, sys, threading, time
        from breakfast_cli.gui.live import Channel, LiveView
        from breakfast_cli.sessions.episode import run_setup

        loop = asyncio.new_event_loop()
        channel = Channel()
        channel.bind(loop)
        kinds = []

        async def page():
            async for text in channel.subscribe():
                kinds.append(text.split(chr(10), 1)[0])

        threading.Thread(target=loop.run_forever, daemon=True).start()
        reader = asyncio.run_coroutine_threadsafe(page(), loop)
        plain = run_setup(["apple"], seed=3).to_json()
        view = LiveView(channel, ["apple"], room_every=0.2)
        watched = run_setup(["apple"], seed=3, observers=[view]).to_json()
        for _ in range(100):
            if "event: table" in kinds:
                break
            time.sleep(0.05)
        for d in (plain, watched):
            d.pop("timing"), d.pop("wall_seconds")
        print(json.dumps({{"world": {WORLD_MODULES}, "scenes": {SCENES_HELD}, "kinds": sorted(set(kinds)),
                          "same": plain == watched, "frames": view.frames, "rooms": view.room_views,
                          "done": view.done}}))
    """, tmp_path)
    assert doc["world"] == [] and doc["scenes"] == []
    assert doc["same"]
    assert {"event: frame", "event: room", "event: table", "event: step", "event: progress"} <= set(doc["kinds"])
    assert doc["frames"] >= 1 and doc["rooms"] >= 2 and doc["done"] == ["apple"]


@pytest.mark.slow
def test_the_gymnasium_env_leaves_the_mind_without_the_world(tmp_path):
    pytest.importorskip("gymnasium")
    doc = _python(f"""
        import json, sys
        from breakfast_cli.env import BreakfastEnv

        env = BreakfastEnv(robot="realistic")
        lay = env.layout
        obs, info = env.reset(seed=2, options={{"breakfast": ["cup"]}})
        table = lay.tables.index(env.scene.table_of("cup").name)
        rewards = []
        for action in (lay.action("navigate", table), lay.action("look", lay.objects.index("cup")),
                       lay.action("done")):
            obs, reward, terminated, truncated, info = env.step(action)
            rewards.append(reward)
        env.close()
        print(json.dumps({{"world": {WORLD_MODULES}, "scenes": {SCENES_HELD}, "terminated": terminated,
                          "outcome": info["outcome"], "rgb": list(obs["rgb"].shape), "rewards": rewards}}))
    """, tmp_path)
    assert doc["world"] == [] and doc["scenes"] == []
    assert doc["terminated"] and doc["outcome"]["objects"][0]["item"] == "cup"
    assert doc["outcome"]["objects"][0]["delivered"] is False and doc["rewards"] == [0.0, 0.0, 0.0]
    assert doc["rgb"][2] == 3 and doc["outcome"]["timing"]["world_cpu_seconds"] > 0


def _without_timings(doc: dict) -> dict:
    doc = json.loads(json.dumps(doc))
    doc.pop("timing"), doc.pop("wall_seconds")
    return doc


@pytest.mark.slow
def test_apart_and_in_one_process_agree(tmp_path):
    """Run where both processes start with the same numerics (base/numerics.py: libm's code is
    chosen when a process starts, so this test's own process may differ from its children)."""
    doc = _python("""
        import json
        from breakfast_cli.sessions.episode import run_setup

        class InProcess:  # an observer that wants the world's objects: both sides in one process
            def attach(self, world, body):
                pass

        apart = run_setup(["cup", "apple"], seed=5).to_json()
        together = run_setup(["cup", "apple"], seed=5, observers=[InProcess()]).to_json()
        print(json.dumps({"apart": apart, "together": together}))
    """, tmp_path)
    apart, together = doc["apart"], doc["together"]
    assert "world_cpu_seconds" in apart["timing"] and "world_cpu_seconds" not in together["timing"]
    assert _without_timings(apart) == _without_timings(together)


def test_driver_answers_only_its_list_and_goes_with_the_socket():
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.world_process import WorldProcess

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    with WorldProcess() as wp:
        told, _ = wp.setup(scene=scene, catalog=catalog, seed=0, robot="realistic", robot_seed=0, start=None,
                        captures=None, video=None, record=None, info={})
        assert len(told) == 3 and told != tuple(scene.robot_start)  # told by hand, with a person's error
        pid = wp._proc.pid
        with pytest.raises(ValueError, match="no operation 'true_base_pose'"):
            wp.port._call("true_base_pose")
        with pytest.raises(Exception, match="no encoder"):
            wp.port.encoders(["base_x"])
        t0 = wp.port.sim_time
        wp.port.step(10)
        assert wp.port.sim_time > t0
    # stopped and reaped: no process of that pid is left
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail(f"the driver {pid} outlived its WorldProcess")


def test_driver_ignores_an_interrupt_and_leaves_when_its_mind_goes(tmp_path):
    import socket
    from multiprocessing.connection import Connection

    ours, theirs = socket.socketpair()
    proc = subprocess.Popen([sys.executable, "-m", "breakfast_cli.world.process", str(theirs.fileno())],
                            pass_fds=(theirs.fileno(),), stdout=subprocess.DEVNULL)
    theirs.close()
    conn = Connection(ours.detach())
    try:
        conn.send(("no such request", None))
        assert conn.recv() == ("err", ("ValueError", "the world's driver has no request 'no such request'"))
        proc.send_signal(signal.SIGINT)  # a terminal's Ctrl-C reaches the whole group: the mind decides
        conn.send(("port", [("hello", ())]))
        status, _ = conn.recv()  # no world yet: an error as data, and the driver still there
        assert status == "err" and proc.poll() is None
    finally:
        conn.close()
    assert proc.wait(timeout=10) == 0


def test_odometry_has_its_own_origin_and_the_localiser_places_it():
    """A Fetch's /odom starts at (0, 0, 0) where its base driver started, not at its pose in
    the map (an odometry that returned the true pose would fail here); the localiser's
    map->odom puts the odometry's base on its belief."""
    import math

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.robot.estimator import make_localiser
    from breakfast_cli.sessions.world_process import WorldProcess

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    start = tuple(scene.dining.approach)  # a start away from the map's origin (the dock is at it)
    assert math.hypot(*start[:2]) > 0.5 and abs(start[2]) > 0.1
    with WorldProcess() as wp:
        told, _ = wp.setup(scene=scene, catalog=catalog, seed=2, robot="realistic", robot_seed=0, start=start,
                        captures=None, video=None, record=None, info={})
        port = wp.port
        assert port.odometry() == (0.0, 0.0, 0.0)
        loc = make_localiser("realistic", scene, told, seed=2)
        port.command_base(0.3, 0.2)
        for _ in range(60):
            port.step(2)
            loc.on_motion(port)
        port.command_base(0.0, 0.0)
        port.step(2)
        odom = port.odometry()
        assert 0.1 < math.hypot(odom[0], odom[1]) < 0.6  # it drove, from its own origin
        x, y, yaw = loc._loc.map_to_odom()
        c, s = math.cos(yaw), math.sin(yaw)
        believed = loc._loc.pose()
        assert math.hypot(x + c * odom[0] - s * odom[1] - believed[0], y + s * odom[0] + c * odom[1] - believed[1]) < 0.05
        assert math.hypot(x - told[0], y - told[1]) < 0.3  # the odometry's origin is near where it started


@pytest.mark.slow
def test_the_mind_finds_things_where_the_world_has_them_not_where_the_scene_file_says(monkeypatch):
    """The audit's plant of perception replaced by the scene file's placements: here the world
    the driver builds has the milk and the juice swapped on their table, while the scene file
    (and the caller's Scene) say otherwise.  A mind that read placements instead of perceiving
    would reach for the juice; this one finds the milk where it is."""
    import dataclasses

    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions import world_process
    from breakfast_cli.sessions.episode import run_setup

    scene = load_scene()
    objects = dict(scene.objects)
    objects["milk"], objects["juice"] = scene.objects["juice"], scene.objects["milk"]
    moved = dataclasses.replace(scene, objects=objects)
    setup = world_process.WorldProcess.setup

    def swapped(self, **spec):
        return setup(self, **{**spec, "scene": moved})

    monkeypatch.setattr(world_process.WorldProcess, "setup", swapped)
    out = run_setup(["milk"], seed=4, scene=scene).to_json()
    milk = out["objects"][0]
    assert milk["delivered"] and not milk["pe"] and milk["mistaken_for"] is None, milk
    assert milk["perceived_error_m"] < 0.02


def test_the_store_is_not_locked_while_the_robot_runs(tmp_path):
    """serve with a robot: the store's lock is taken to choose and to log the day, not held
    through the run, so another command can write to the store meanwhile."""
    from filelock import FileLock, Timeout

    from breakfast_cli.memory import stm
    from breakfast_cli.planning.serving import serve_once
    from breakfast_cli.sessions.app_state import AppState

    from typer.testing import CliRunner

    from breakfast_cli.command_line.app import app

    assert CliRunner().invoke(app, ["--home", str(tmp_path / "home"), "teach", "quick", "--items", "milk"]).exit_code == 0
    state = AppState(tmp_path / "home")
    seen = {}

    def execute(items, steps):
        try:
            FileLock(str(tmp_path / "home" / ".lock")).acquire(timeout=2.0)  # another process's writer would wait here
            seen["free"] = True
        except Timeout:
            seen["free"] = False
        return {"correct": True}

    served = serve_once(state, "quick", 0, execute=execute)
    assert seen == {"free": True}
    assert served.day == 1 and stm.load(state.store).days[-1].correct is True


def test_the_gripper_state_is_the_fingers_joints_not_the_pads_contacts(monkeypatch):
    """The audit's plant of a gripper state computed from the pads' contacts: a Fetch's gripper
    action knows its fingers' gap, speed and effort, nothing of touch.  Here the fingers have
    closed on nothing (at their goal, not stalled); then every contact query says both pads
    press on the milk, while the physics goes on as it was.  The state the mind is sent must
    still be the stall rule over the joints' readings (port.fetch.gripper_state_of), before and
    after a few more steps: one that read the contacts (now or while stepping) would say
    stalled."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.port.fetch import gripper_state_of
    from breakfast_cli.world.body import RobotBody
    from breakfast_cli.world.driver import serve_hardware
    from breakfast_cli.world.rig import build_hardware
    from breakfast_cli.world.world import open_world

    catalog = load_catalog()
    with open_world(load_scene(catalog=catalog), catalog, seed=0, settle=0.0) as world:
        body, hw, _, _ = build_hardware(world, "ideal", 0, 0)
        port = serve_hardware(hw)
        try:
            port.gripper_command(0.0, 40.0)
            port.step(240)
            honest = port.gripper_state()
            assert honest["reached_goal"] and not honest["stalled"]
            milk = world.bodies["milk"]
            real = body.p.getContactPoints

            def pressed(*args, **kw):
                pts = list(real(*args, **kw))
                if kw.get("bodyA") == body.body and kw.get("linkIndexA") in body.fingers:
                    pts.append((0, body.body, milk, kw["linkIndexA"], -1, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0),
                                (0.0, 0.0, 1.0), -0.001, 25.0, 0.0, (1.0, 0.0, 0.0), 0.0, (0.0, 1.0, 0.0)))
                return pts

            monkeypatch.setattr(body.p, "getContactPoints", pressed)
            monkeypatch.setattr(RobotBody, "finger_contacts", lambda self: (4, 4))
            assert body.finger_contacts() == (4, 4)  # the lie is in place for anyone who asks
            for _ in range(3):
                state = port.gripper_state()
                assert state == gripper_state_of(*body.gripper_reading(), 0.0), state
                assert not state["stalled"] and state["reached_goal"]
                port.step(24)
        finally:
            port.close()


def test_the_drivers_requests_are_its_documented_list_and_answer_no_truth():
    """The audit's plant of Gymnasium info with the base truth: with the world apart, the env's
    process can learn the truth only through a request of the driver's.  Its requests are these
    and no other (one more is a new door, to be argued for here), and none of the env's answers
    carries a pose: the reward's per-object outcomes are the scorer's fields, the picture a Frame
    without its camera pose."""
    import ast
    import inspect

    from breakfast_cli.world import process

    tree = ast.parse(inspect.getsource(process.serve))
    kinds = {c.comparators[0].value for c in ast.walk(tree) if isinstance(c, ast.Compare)
             and isinstance(c.left, ast.Name) and c.left.id == "kind" and isinstance(c.comparators[0], ast.Constant)}
    assert kinds == {"port", "setup", "score", "score_objects", "head_view", "judge_camera", "record", "discard",
                     "close"}
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.robot.executor import ObjectReport
    from breakfast_cli.sessions.world_process import WorldProcess

    catalog = load_catalog()
    with WorldProcess() as wp:
        wp.setup(scene=None, catalog=catalog, seed=0, robot="realistic", robot_seed=0, start=None, captures=None,
                 video=None, record=None, info={})
        frame = wp.head_view([0, 1, 2], "qvga")
        assert frame.pose is None and frame.label_mask is None
        [outcome] = wp.score_objects([ObjectReport("milk", graspable=True, attempts=1)], {})
        assert not any(k in outcome for k in ("base", "true_base", "pose", "position"))
        assert set(outcome) >= {"item", "delivered", "pe", "me", "ge"}
