"""The robot's mind cannot reach the world's truth (issue: the realistic robot, part 5).

Statically, the import-linter contract "mind" (pyproject.toml, run by tests/test_layers.py):
no module of breakfast_cli.robot imports the world or the sessions that own both sides, not
even through another module.  Dynamically: a real setup (and a camera
calibration) runs with every pybullet function wrapped, and no call made from a robot module
may touch the world's physics client: the robot plans on its own model client and senses
through the Hardware.
"""

from __future__ import annotations

import sys

import pytest

import pybullet as pb  # noqa: E402

# pybullet's pure maths: these take a client id but read no client's state
PURE_MATH = {"getQuaternionFromEuler", "getEulerFromQuaternion", "getMatrixFromQuaternion", "multiplyTransforms",
             "invertTransform", "getDifferenceQuaternion", "getAxisAngleFromQuaternion",
             "getQuaternionFromAxisAngle", "getQuaternionSlerp", "rotateVector", "computeViewMatrix",
             "computeProjectionMatrixFOV", "computeViewMatrixFromYawPitchRoll", "calculateVelocityQuaternion"}


def _run_wrapped(monkeypatch, robot="realistic", job=None):
    from breakfast_cli.sessions.episode import run_setup

    world_clients: set[int] = set()
    offending: list[str] = []
    robot_calls = {"n": 0}
    real_connect = pb.connect

    def connect(*a, **k):
        cid = real_connect(*a, **k)
        stack = [f.f_globals.get("__name__", "") for f in _frames()]
        if "breakfast_cli.world.world" in stack:
            world_clients.add(cid)
        return cid

    def _frames():
        f = sys._getframe(2)
        while f is not None:
            yield f
            f = f.f_back

    def reached_from_robot(frame) -> str | None:
        """The robot module behind this call, unless it came through the Hardware."""
        while frame is not None:
            mod = frame.f_globals.get("__name__", "")
            if mod == "breakfast_cli.world.hardware":
                return None
            if mod.startswith("breakfast_cli.robot"):
                return mod
            frame = frame.f_back
        return None

    def wrap(name, fn):
        def wrapper(*a, **k):
            caller = sys._getframe(1)
            if caller.f_globals.get("__name__", "").startswith("breakfast_cli.robot"):
                robot_calls["n"] += 1
            if name not in PURE_MATH and k.get("physicsClientId", 0) in world_clients:
                mod = reached_from_robot(caller)
                if mod is not None:
                    offending.append(f"{mod} reached pybullet.{name} on the world's client")
            return fn(*a, **k)
        return wrapper

    for name in dir(pb):
        fn = getattr(pb, name)
        if callable(fn) and not name.startswith("_") and name != "connect" and not isinstance(fn, type):
            monkeypatch.setattr(pb, name, wrap(name, fn))
    monkeypatch.setattr(pb, "connect", connect)
    # an observer that wants the world (a GUI's live view) keeps world and mind in this one process
    # (sessions/episode._split_observers): that path is the one a wrapped pybullet can watch
    result = job() if job is not None else run_setup(["milk"], seed=3, robot=robot, observers=[_InOneProcess()])
    return result, world_clients, offending, robot_calls["n"]


class _InOneProcess:
    def attach(self, world, body) -> None:
        pass


@pytest.mark.slow
def test_a_setup_never_touches_the_world_from_the_robot(monkeypatch):
    result, world_clients, offending, n = _run_wrapped(monkeypatch)
    assert world_clients, "the world's client was not seen being created"
    assert n > 1000, "the wrapper saw no robot calls: the check would be vacuous"
    assert not offending, offending[:5]
    assert result.robot["kind"] == "realistic"


# calibrate --sim runs its world in a driver process of its own: no call of this process's
# robot can reach it (tests/test_mind_apart.py: the mind's process never imports the world)


def test_the_executor_is_never_handed_the_world():
    import inspect

    from breakfast_cli.robot.executor import Executor

    params = list(inspect.signature(Executor.__init__).parameters)
    assert "world" not in params and "hardware" in params
