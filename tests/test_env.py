"""The Gymnasium environment (breakfast_cli.env): the API contract, a random agent, and the
planner agent reaching serve --sim's outcome for the same seed."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from tests_support import require_extra

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped
gymnasium = require_extra("gymnasium", "env")


@pytest.mark.slow
def test_check_env_passes():
    from gymnasium.utils.env_checker import check_env

    from breakfast_cli.env import BreakfastEnv

    env = BreakfastEnv(render_mode="rgb_array", max_steps=5)
    try:
        check_env(env)
    finally:
        env.close()


def test_registered_and_made_by_id():
    import breakfast_cli.env  # noqa: F401

    env = gymnasium.make("breakfast/SetTable-v0", robot="ideal")
    assert env.unwrapped.robot == "ideal"
    assert env.action_space.shape == (3,) and "rgb" in env.observation_space.spaces
    env.close()


def _episode(env, obs, info, act):
    total, trace = 0.0, []
    while True:
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        total += reward
        assert env.observation_space.contains(obs), info["action"]
        assert isinstance(info["ok"], bool) and isinstance(info["why"], str)
        trace.append((info["action"], info["ok"], info["invalid"], info["sim_time"]))
        if terminated or truncated:
            return total, trace, info


@pytest.mark.slow
def test_random_agents_run_and_the_rewards_add_up():
    from breakfast_cli.env import BreakfastEnv, RandomAgent

    env = BreakfastEnv(max_steps=15)
    for k, make_agent in enumerate((lambda: RandomAgent(env, seed=5), lambda: env.action_space.sample)):
        obs, info = env.reset(seed=5 + k)  # a seeded random request
        assert env.observation_space.contains(obs)
        assert info["breakfast"] and obs["request"].sum() == len(info["breakfast"])
        env.action_space.seed(5)
        agent = make_agent()
        total, trace, info = _episode(env, obs, info, agent.act if hasattr(agent, "act") else lambda o, i: agent())
        assert len(trace) <= 15
        outcome = info["outcome"]
        assert total == sum(o["delivered"] for o in outcome["objects"])  # the rewards sum to what ended up set
        assert {o["item"] for o in outcome["objects"]} == set(env.items)
        for o in outcome["objects"]:
            assert {"pe", "me", "ge", "delivered", "note"} <= set(o)
        if k == 0:  # the meaningful random agent drives, looks and picks (the seed's episode does)
            done = {a.split()[0] for a, ok, invalid, _ in trace if ok and not invalid}
            assert {"drive", "pick", "place"} <= done, trace
            assert trace[-1][3] > 10.0 and len(trace) == 15
    with pytest.raises(Exception, match="call reset"):
        env.step(env.action_space.sample())
    env.close()


def test_the_observation_holds_the_robots_beliefs_not_the_truth():
    from breakfast_cli.env import BreakfastEnv

    env = BreakfastEnv(robot="realistic")
    lay = env.layout
    obs, _ = env.reset(seed=2, options={"breakfast": ["cup"]})
    t0 = obs["rgb"].copy()
    # invalid actions change nothing and take no simulated time
    for action in (lay.action("pick", 0), lay.action("place", 0, 1), lay.action("look", 0),
                   lay.action("ask_user", lay.objects.index("cup"), 0)):
        obs, reward, terminated, truncated, info = env.step(action)
        assert info["invalid"] and not info["ok"] and info["sim_time"] == 0.0 and reward == 0.0
    obs, _, _, _, info = env.step(lay.action("navigate", lay.tables.index(env.scene.table_of("cup").name)))
    assert info["ok"] and info["sim_time"] > 1.0
    est = env.unwrapped.ex.robot.base_pose()  # the truth is in the world's process, not here
    np.testing.assert_allclose(obs["base"], est, atol=1e-5)
    assert not np.array_equal(obs["rgb"], t0)  # it drove: the head view changed
    obs, _, _, _, info = env.step(lay.action("look", lay.objects.index("cup")))
    assert info["ok"] and lay.objects.index("cup") in obs["det_label"]
    n = int((obs["det_label"] < len(lay.objects)).sum())
    assert n >= 1 and np.all(np.diff(obs["det_score"][:n]) <= 0)  # most confident first
    k = list(obs["det_label"]).index(lay.objects.index("cup"))  # the first cup: the one the look chose
    np.testing.assert_allclose(obs["det_xyz"][k], env.ex.last_view.chosen.position, atol=1e-6)
    *_, info = env.step(lay.action("done"))
    assert info["outcome"]["robot"]["localisation_error_m"]["max"] > 1e-4  # the estimate, with its error
    env.close()


def test_bad_requests_and_options_are_one_line_errors():
    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.env import BreakfastEnv

    for kwargs, message in (({"robot": "android"}, "unknown robot"), ({"camera": "4k"}, "unknown camera mode"),
                            ({"max_steps": 0}, "max_steps"), ({"household": "castle"}, "unknown household")):
        with pytest.raises(BreakfastError, match=message):
            BreakfastEnv(**kwargs)
    env = BreakfastEnv()
    for options, message in (({"breakfast": ["toast"]}, "unknown object 'toast'"),
                             ({"breakfast": "cup"}, "a list of object names"),
                             ({"guests": 2}, "unknown reset option")):
        with pytest.raises(BreakfastError, match=message):
            env.reset(seed=0, options=options)
    env.close()


def test_without_gymnasium_the_import_names_the_extra(monkeypatch):
    for name in [m for m in sys.modules if m == "breakfast_cli.env" or m.startswith("breakfast_cli.env.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "gymnasium", None)
    with pytest.raises(ModuleNotFoundError) as err:
        import breakfast_cli.env  # noqa: F401
    assert str(err.value) == "breakfast_cli.env needs gymnasium: pip install 'breakfast-cli[env]'"


@pytest.mark.parametrize("household, seed, breakfast", [("tidy", 3, "milk-and-banana"),
                                                         ("cluttered", 1, "fruit-plate")])
@pytest.mark.slow
def test_the_planner_agent_reaches_serve_sims_outcome(run, taught, household, seed, breakfast):
    """serve --sim runs recovery's retries inside the executor; the planner agent replays the
    plan's steps only, so both run with --no-recovery.  Everything but the wall time is
    byte-identical: the per-object outcomes, sim seconds and the robot's belief errors.
    Tidy seed 3 sets all three; cluttered seed 1 fails a pick (the apple: no collision-free
    grasp from any base pose), so the agent's skipping of a failed object's steps is checked
    too."""
    import subprocess
    import sys
    import textwrap

    from breakfast_cli.base.numerics import pinned_env

    # serve --sim's world runs in its driver process, started with the pinned numerics; the env
    # holds its world in its own process: both run in a process started the same way
    # (base/numerics.py: libm's code is chosen when a process starts)
    code = textwrap.dedent(f"""
        import json
        from typer.testing import CliRunner
        from breakfast_cli.command_line.app import app
        from breakfast_cli.env import BreakfastEnv, PlannerAgent

        res = CliRunner().invoke(app, ["serve", {breakfast!r}, "--sim", "--seed", "{seed}", "--household",
                                       {household!r}, "--no-recovery", "--json"])
        assert res.exit_code == 0, res.output
        doc = json.loads(res.stdout)
        env = BreakfastEnv(recovery=False, household={household!r})
        obs, info = env.reset(seed={seed}, options={{"breakfast": doc["items"]}})
        plan = [s.to_json() for s in env.plan]
        agent, total, steps = PlannerAgent(env), 0.0, 0
        while True:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs, info))
            total += reward
            steps += 1
            if terminated or truncated:
                break
        env.close()
        print(json.dumps({{"doc": doc, "plan": plan, "total": total, "steps": steps, "terminated": terminated,
                          "outcome": info["outcome"]}}))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=pinned_env(), timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    got = json.loads(out.stdout.strip().splitlines()[-1])
    doc, total, steps, terminated = got["doc"], got["total"], got["steps"], got["terminated"]
    assert got["plan"] == doc["plan"]
    assert terminated and steps <= len(doc["plan"]) + 1  # + "done" when something failed
    outcome = got["outcome"]
    for d in (doc, outcome):
        assert d.pop("wall_seconds") > 0
    mine = {k: outcome[k] for k in ("correct", "objects", "sim_seconds", "robot")}
    theirs = {k: doc[k] for k in ("correct", "objects", "sim_seconds", "robot")}
    assert json.dumps(mine, sort_keys=True) == json.dumps(theirs, sort_keys=True)
    assert total == sum(o["delivered"] for o in outcome["objects"]) >= 1
    assert doc["robot"]["household"] == household and doc["robot"]["recovery"] is False
    if household == "cluttered":  # the case is there for its failures: make sure it still has them
        assert sum(bool(o["note"]) for o in outcome["objects"]) >= 1, outcome["objects"]
    assert any(o["user_fetch"] for o in outcome["objects"])  # the banana: ask_user was replayed too
