"""Surprises stay personal (issue 8, item 6): no object the user never showed, the reachable
set reported at once, a one-breakfast memory treated alike by surprise and reproduce."""

import json
import time

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from breakfast_cli.creativity import Creator, surprise
from breakfast_cli.creativity.sampler import row_keys
from breakfast_cli.house.catalog import load_catalog
from conftest import snapshot

CAT = load_catalog()


def brute_force_reachable(creator) -> int:
    """Every subset of the memory's objects, through the real pipeline's checks."""
    on = np.flatnonzero(creator.sampler.support)
    codes = np.arange(1 << len(on))
    rows = np.zeros((len(codes), len(CAT)), dtype=bool)
    rows[:, on] = (codes[:, None] >> np.arange(len(on))) & 1 == 1
    keep = rows[:, creator.food_mask].any(axis=1) & creator.repairer.valid(rows)
    return int((keep & ~np.isin(row_keys(rows), creator.memory_keys)).sum())


def test_the_issue_reproducer(run, taught):
    """`surprise --seed 3 --count 47` on paper-7: before, 8 of them held juice, tea, glass, berries
    or fork (never shown) and it ended with 'no new breakfast found in 1000000 samples'."""
    before = snapshot(taught)
    t0 = time.perf_counter()
    result = run("surprise", "--seed", "3", "--count", "47", "--json")
    assert time.perf_counter() - t0 < 10
    found = json.loads(result.stdout)
    assert "warning: only 43 new breakfasts are reachable from this memory" in result.stderr
    assert 1 <= len(found) <= 43 and len({tuple(s["items"]) for s in found}) == len(found)
    shown = {i for b in run.json("memory", "list") for i in b["items"]}
    assert {i for s in found for i in s["items"]} <= shown
    after = snapshot(taught)
    assert "surprises.json" in after  # the proposal is remembered (surprise accept/reject), nothing else changes
    assert {k: v for k, v in after.items() if k != "surprises.json"} == before


def test_surprises_use_only_the_users_objects_at_any_jitter():
    memory = [("milk", "cup"), ("milk", "cereal", "bowl", "spoon"), ("apple", "orange", "banana"), ("honey", "milk", "cup")]
    shown = {i for b in memory for i in b}
    for jitter in (0.01, 0.1, 0.3, 1.0):
        for s in surprise(memory, CAT, seed=1, count=5, jitter=jitter):
            assert set(s.items) <= shown and set(s.sampled) <= shown


@settings(max_examples=40, deadline=None)
@given(st.lists(st.sets(st.sampled_from(CAT.names[:12]), min_size=1, max_size=5), min_size=1, max_size=6))
def test_reachable_count_matches_enumeration(sets):
    memory = sorted({CAT.canonical(s) for s in sets if any(CAT.get(i).is_food for i in s)})
    if not memory:
        return
    creator = Creator(memory, CAT)
    assert creator.reachable_new() == brute_force_reachable(creator)


def test_reachable_on_the_presets():
    from breakfast_cli.experiments.creativity import load_presets

    presets = load_presets(["all"], CAT)
    assert Creator(presets["paper-7"], CAT).reachable_new() == 43
    for name, memory in presets.items():
        assert Creator(memory, CAT).reachable_new() > 0, name


def test_reproduce_treats_a_one_breakfast_memory_as_surprise_does(run, tmp_path):
    one = tmp_path / "one.yaml"
    one.write_text("breakfasts:\n  - {name: cereal, items: [milk, cereal, bowl, spoon]}\n")
    result = run("reproduce", "creativity", "--preset", one, "--seeds", "0..2", "--json")
    assert "no new breakfast is reachable from this memory" in result.stderr
    doc = json.loads(result.stdout)[0]
    assert doc["reachable_new"] == 0 and all(r["distinct_new"] == 0 for r in doc["runs"])
    run("teach", "--from-file", one)
    assert "no new breakfast is reachable from this memory" in run("surprise", code=2).stderr


def test_asking_for_more_than_sampling_finds_returns_the_found(run, home):
    for i, items in enumerate(["milk,cup", "apple", "milk,cup,banana"]):
        run("teach", f"b{i}", "--items", items)
    result = run("surprise", "--seed", "0", "--count", "20", "--jitter", "0", "--json")
    found = json.loads(result.stdout)
    assert found and "warning: " in result.stderr


def test_two_of_the_papers_table3_options_break_its_own_table1_rules():
    """docs/creativity.md, "Table III": in Table I apple only ever comes with orange and banana
    (the fruit plate), so any co-occurrence reading makes apple need both; options 2 and 3 lack them."""
    from breakfast_cli.creativity import learn_rules
    from breakfast_cli.experiments.creativity import load_presets
    from breakfast_cli.experiments.paper_tables import PAPER_TABLE3

    graph = learn_rules(load_presets(["paper-7"], CAT)["paper-7"], CAT)
    broken = [i for i, row in enumerate(PAPER_TABLE3, 1) if not graph.is_valid([x.strip() for x in row[0].split(",")])]
    assert broken == [2, 3]
    assert graph.failures(["apple", "milk", "cereal", "spoon", "bowl"]) == [("apple", "foods", (("orange", "banana"),))]
