"""How a --sim run sets up its robot is one frozen value (sessions/run_options.py), checked when
it is made and handed down whole: the robot kind is decided there, and its JSON is the shard's
setup_options and a recording's labels, unchanged."""

from __future__ import annotations

import dataclasses

import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.sessions.run_options import RunOptions

CORRECTION = {"translation_m": [0.001, 0.0, 0.0], "rotation_xyzw": [0.0, 0.0, 0.0, 1.0]}


def test_frozen_and_round_trips_through_its_json():
    opts = RunOptions("realistic", False, 4, CORRECTION)
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.robot = "ideal"
    assert opts.to_json() == {"robot": "realistic", "recovery": False, "robot_seed": 4, "camera_correction": CORRECTION}
    assert RunOptions.from_json(opts.to_json()) == opts
    assert RunOptions.from_json({}) == RunOptions() and RunOptions().calibrated is False


def test_the_ideal_robot_carries_no_correction():
    opts = RunOptions("ideal", True, 0, CORRECTION)
    assert opts.correction is None and not opts.calibrated


@pytest.mark.parametrize("kwargs, message", [
    ({"robot": "android"}, "unknown robot 'android'"),
    ({"robot_seed": -1}, "--robot-seed must be an integer"),
    ({"robot_seed": True}, "--robot-seed must be an integer"),
])
def test_bad_options_are_one_line_when_made(kwargs, message):
    with pytest.raises(BreakfastError, match=message):
        RunOptions(**kwargs)
    with pytest.raises(BreakfastError, match="unknown run option 'speed'"):
        RunOptions.from_json({"speed": 2})


def test_run_setup_takes_the_options_whole(monkeypatch):
    """run_setup's robot keywords and its ``options`` make the same RunOptions; the apart path is
    handed that one value."""
    from breakfast_cli.sessions import episode

    seen = []
    monkeypatch.setattr(episode, "_run_apart", lambda *a, **k: seen.append(a[6]))
    episode.run_setup(["milk"], seed=0, robot="ideal", recovery=False, robot_seed=2, detect=lambda *a: [])
    episode.run_setup(["milk"], seed=0, options=RunOptions("ideal", False, 2), detect=lambda *a: [])
    assert seen == [RunOptions("ideal", False, 2)] * 2
    with pytest.raises(BreakfastError, match="unknown robot"):
        episode.run_setup(["milk"], robot="android", detect=lambda *a: [])
