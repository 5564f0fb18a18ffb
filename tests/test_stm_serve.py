from collections import Counter

import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.memory.stm import Day, ShortTermMemory, least_eaten


def test_window_counts_only_last_k_days():
    days = [Day(i, name, (), "requested") for i, name in enumerate(["a", "a", "b", "c", "c", "c"], 1)]
    stm = ShortTermMemory(3, days)  # next day 7: window is days 4..6
    assert stm.counts(["a", "b", "c", "d"]) == {"a": 0, "b": 0, "c": 3, "d": 0}
    stm.k = 5  # days 2..6
    assert stm.counts(["a", "b", "c"]) == {"a": 1, "b": 1, "c": 3}


def test_least_eaten_is_argmin_with_seeded_ties():
    assert least_eaten({"a": 2, "b": 0, "c": 1}, seed=0, day=1) == "b"
    counts = {"a": 0, "b": 0, "c": 0, "d": 5}
    picks = [least_eaten(counts, seed=s, day=1) for s in range(60)]
    assert set(picks) == {"a", "b", "c"}  # never d, every tied option reachable
    assert picks == [least_eaten(counts, seed=s, day=1) for s in range(60)]  # same seed, same pick
    with pytest.raises(BreakfastError):
        least_eaten({}, seed=0, day=1)


def test_serve_requested_logs_next_day(run, taught):
    first = run.json("serve", "honey-milk")
    assert first["breakfast"] == "honey-milk" and first["reason"] == "requested" and first["day"] == 1
    assert sorted(first["items"]) == ["cup", "honey", "milk"]
    assert run.json("serve", "fruit-plate")["day"] == 2
    window = run.json("stm", "show")["window"]
    assert [d["breakfast"] for d in window] == ["honey-milk", "fruit-plate"]


def test_serve_without_name_picks_least_eaten(run, taught):
    names = [b["name"] for b in run.json("memory", "list")]
    for name in names[:-1]:
        run("serve", name, "--stm-days", "7")  # a window that still holds all six days
    pick = run.json("serve", "--seed", "1")
    assert pick["reason"] == "least-eaten" and pick["breakfast"] == names[-1]


def test_window_forgets_old_days(run, taught):
    run("serve", "fruit-plate", "--stm-days", "2")
    run("serve", "honey-milk")
    run("serve", "milk-in-a-cup")  # fruit-plate (day 1) is now outside a 2-day window
    shown = run.json("stm", "show")
    assert shown["k"] == 2 and shown["counts"]["fruit-plate"] == 0 and "fruit-plate" in shown["least_eaten"]


def test_stm_choice_is_reproducible(run, taught, tmp_path):
    picks = []
    for trial in range(2):
        h = tmp_path / f"t{trial}"
        run("--home", h, "teach", "--from-file", "paper-7")
        picks.append([run.json("--home", h, "serve", "--seed", "7", "--stm-days", "7")["breakfast"] for _ in range(7)])
    assert picks[0] == picks[1]
    assert sorted(picks[0]) == sorted(b["name"] for b in run.json("memory", "list"))  # 7 days, 7 different


def test_eat_counts_like_serving(run, taught):
    names = [b["name"] for b in run.json("memory", "list")]
    for name in names[1:]:
        run("eat", name, "--stm-days", "7")
    assert run.json("serve", "--seed", "3")["breakfast"] == names[0]
    assert run.json("stm", "show")["window"][0]["reason"] == "eaten"


def test_serve_prints_plan_for_people(run, taught):
    out = run("serve", "cereal-with-milk").stdout
    assert "pick up the milk" in out and "ask the user to bring the bowl" in out


def test_stm_clear(run, taught):
    run("serve", "fruit-plate")
    run("stm", "clear")
    assert run.json("stm", "show")["window"] == []
    assert run.json("serve", "fruit-plate")["day"] == 1


def test_stm_serves_every_option_once_before_repeating(run, taught):
    picks = Counter(run.json("serve", "--seed", "0", "--stm-days", "7")["breakfast"] for _ in range(14))
    assert set(picks.values()) == {2}
