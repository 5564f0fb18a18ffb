"""Property tests: for random memories, surprises are new, non-empty, food-bearing and valid."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.creativity import Creator, Repairer, learn_rules, surprise
from breakfast_cli.house.catalog import load_catalog

CAT = load_catalog()
FOODS = CAT.foods
NAMES = CAT.names


@st.composite
def breakfast(draw):
    foods = draw(st.sets(st.sampled_from(FOODS), min_size=1, max_size=4))
    utensils = draw(st.sets(st.sampled_from(CAT.utensils), max_size=3))
    return CAT.canonical(foods | utensils)


memories = st.lists(breakfast(), min_size=2, max_size=9, unique=True)
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(memory=memories, seed=st.integers(0, 2**32 - 1), count=st.integers(1, 3), jitter=st.sampled_from([0.0, 0.01, 0.1]))
def test_every_surprise_is_new_nonempty_food_bearing_and_valid(memory, seed, count, jitter):
    try:
        found = surprise(memory, CAT, seed=seed, count=count, jitter=jitter, max_attempts=300)
    except BreakfastError as exc:  # allowed only as the bounded "nothing new" outcomes
        if "is reachable" in str(exc):
            assert Creator(memory, CAT, jitter).reachable_new() == 0
        else:
            assert "no new breakfast found" in str(exc)
        return
    graph = learn_rules(memory, CAT)
    shown = {i for b in memory for i in b}
    assert 1 <= len(found) <= count
    assert (len(found) < count) == (found.note is not None)  # fewer than asked for: said so
    if found.reachable is not None:
        assert len(found) <= found.reachable
    assert len({s.items for s in found}) == len(found)
    for s in found:
        assert set(s.items) <= shown  # only objects the user showed
        assert s.items and s.items not in memory
        assert any(CAT.get(i).is_food for i in s.items)
        assert graph.is_valid(s.items)
        assert s.items == CAT.canonical(s.items)
        assert set(s.sampled) <= set(s.items)
        assert {a.item for a in s.added} == set(s.items) - set(s.sampled)


@SETTINGS
@given(memory=memories, data=st.data())
def test_rules_hold_for_memory_and_repair_always_ends_valid(memory, data):
    graph = learn_rules(memory, CAT)
    assert all(graph.is_valid(m) for m in memory)  # the rules never reject what the user showed
    rep = Repairer(graph)
    sets = data.draw(st.lists(st.sets(st.sampled_from(NAMES), min_size=1), min_size=1, max_size=5))
    for s in sets:
        items, added = rep.repair(tuple(s))
        assert graph.is_valid(items)
        assert set(s) <= set(items)
        assert len(added) == len(set(items) - set(s))
        assert all(a.for_ in items and a.rule.startswith(a.for_ + " needs ") for a in added)
    batch = np.zeros((len(sets), len(CAT)), dtype=bool)
    for r, s in enumerate(sets):
        batch[r, [CAT.index(i) for i in s]] = True
    assert rep.valid(rep.repair_many(batch)[0]).all()
