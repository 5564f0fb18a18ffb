"""Creativity library: the learned rules, repair, sampler and surprise (paper, "Creating New Breakfast Options")."""

from __future__ import annotations

import numpy as np
import pytest

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.creativity import Creator, GaussianSampler, Repairer, learn_rules, surprise
from breakfast_cli.creativity.sampler import row_keys
from breakfast_cli.house.catalog import Catalog, CatalogObject, load_catalog
from breakfast_cli.house.resources import preset_path
from breakfast_cli.memory.episodic import load_preset

CAT = load_catalog()


def preset(name):
    return [b.items for b in load_preset(preset_path(name), CAT)]


def rule(graph, food):
    return graph.to_json()["foods"][food]


def synthetic_catalog(foods, utensils):
    obj = lambda n, k: CatalogObject(n, k, True, "box", (0.1, 0.1, 0.1), (0.5, 0.5, 0.5), 0.1)  # noqa: E731
    return Catalog(tuple([obj(f, "food") for f in foods] + [obj(u, "utensil") for u in utensils]))


# -- rules ------------------------------------------------------------------------------------


def test_paper7_worked_rules():
    g = learn_rules(preset("paper-7"), CAT)
    assert rule(g, "milk") == {"utensils": [["cup"], ["bowl", "spoon"]], "foods": None}
    assert rule(g, "cereal") == {"utensils": [["bowl", "spoon"]], "foods": [["milk"]]}
    assert rule(g, "apple")["utensils"] is None
    assert rule(g, "honey") == {"utensils": [["cup"], ["bowl", "spoon"]], "foods": [["milk"]]}
    # apple only ever came as {apple, orange, banana}: the "imperfect" rule the paper's figure notes
    assert rule(g, "apple")["foods"] == [["orange", "banana"]]
    assert set(g.rules) == {"milk", "cereal", "apple", "orange", "honey", "banana"}  # foods in memory only


def test_figure_style_example():
    """Three taught breakfasts as in the paper's knowledge-graph figure, and its repair."""
    memory = [("milk", "cup"), ("milk", "cereal", "bowl", "spoon"), ("apple", "banana")]
    g = learn_rules([CAT.canonical(m) for m in memory], CAT)
    assert rule(g, "milk") == {"utensils": [["cup"], ["bowl", "spoon"]], "foods": None}
    assert rule(g, "cereal") == {"utensils": [["bowl", "spoon"]], "foods": [["milk"]]}
    # apple and banana need no utensil but need each other ("imperfect or unconventional")
    assert rule(g, "apple") == {"utensils": None, "foods": [["banana"]]}
    assert rule(g, "banana") == {"utensils": None, "foods": [["apple"]]}
    items, added = Repairer(g).repair(("milk", "cereal", "spoon", "apple"))
    assert set(items) == {"milk", "cereal", "bowl", "spoon", "apple", "banana"}
    assert [(a.item, a.for_) for a in added] == [("bowl", "cereal"), ("banana", "apple")]


@pytest.mark.parametrize(
    "setups, expected",
    [
        # independent utensils: each is its own combination
        ([("x", "a"), ("x", "b")], [["a"], ["b"]]),
        # interdependent (mutually implying) utensils form one combination
        ([("x", "a", "b"), ("x", "c")], [["a", "b"], ["c"]]),
        # one-way dependent: a and b only ever come with c, c also alone -> only {c}
        ([("x", "a", "b", "c"), ("x", "c")], [["c"]]),
        # a -> c one-way, b independent
        ([("x", "a", "c"), ("x", "c"), ("x", "b")], [["b"], ["c"]]),
        # always the same utensils: one combination of all of them
        ([("x", "a", "b"), ("x", "a", "b", "y")], [["a", "b"]]),
    ],
)
def test_combination_reading(setups, expected):
    cat = synthetic_catalog(["x", "y"], ["a", "b", "c"])
    g = learn_rules([cat.canonical(s) for s in setups], cat)
    assert rule(g, "x")["utensils"] == expected


def test_no_utensil_seen_means_none_required():
    cat = synthetic_catalog(["x", "y"], ["a"])
    g = learn_rules([cat.canonical(s) for s in [("x", "a"), ("x", "y")]], cat)
    assert rule(g, "x")["utensils"] is None  # once without a utensil
    assert rule(g, "x")["foods"] is None  # once without another food
    assert rule(g, "y") == {"utensils": None, "foods": [["x"]]}


def test_unconventional_rules_are_personal():
    g = learn_rules(preset("unconventional-12"), CAT)
    assert rule(g, "cereal") == {"utensils": [["bowl"]], "foods": None}  # cereal, no milk
    assert rule(g, "yogurt")["utensils"] == [["spoon"]]
    assert rule(g, "coffee")["utensils"] == [["glass"]]
    items, added = Repairer(g).repair(("cereal",))
    assert items == ("cereal", "bowl") and [a.item for a in added] == ["bowl"]
    # the paper's example from this experiment is valid here and not under paper-7's rules
    example = ("apple", "cereal", "bowl", "spoon", "yogurt", "peanut_butter")
    assert g.is_valid(example)
    assert not learn_rules(preset("paper-7"), CAT).is_valid(("cereal", "bowl", "spoon"))


@pytest.mark.parametrize("name", ["paper-7", "large-20", "unconventional-12"])
def test_every_taught_breakfast_is_valid_under_its_graph(name):
    memory = preset(name)
    g = learn_rules(memory, CAT)
    assert all(g.is_valid(m) for m in memory)
    assert Repairer(g).valid(g.memory.astype(bool)).all()


# -- repair -----------------------------------------------------------------------------------


def test_repair_cereal_milk_spoon_adds_bowl():
    rep = Repairer(learn_rules(preset("paper-7"), CAT))
    items, added = rep.repair(("cereal", "milk", "spoon"))
    assert items == ("milk", "cereal", "bowl", "spoon")
    assert [a.to_json() for a in added] == [
        {"item": "bowl", "for": "cereal", "rule": "cereal needs utensils {bowl, spoon}"}
    ]


def test_repair_chains_through_added_foods():
    rep = Repairer(learn_rules(preset("paper-7"), CAT))
    items, added = rep.repair(("honey",))
    assert rep.graph.is_valid(items)
    assert [(a.item, a.for_) for a in added] == [("milk", "honey"), ("cup", "milk")]


def test_repair_prefers_fewest_new_then_most_frequent():
    cat = synthetic_catalog(["x"], ["a", "b", "c", "e"])
    memory = [cat.canonical(s) for s in [("x", "a", "b"), ("x", "a", "b", "e"), ("x", "a", "b", "e"), ("x", "c")]]
    rep = Repairer(learn_rules(memory, cat))
    assert rule(rep.graph, "x")["utensils"] == [["a", "b"], ["c"]]
    assert rep.repair(("x",))[0] == ("x", "c")  # 1 new beats 2 new
    assert rep.repair(("x", "a"))[0] == ("x", "a", "b")  # both 1 new: {a, b} seen 3 times, {c} once


def test_repair_many_matches_one_at_a_time():
    rep = Repairer(learn_rules(preset("large-20"), CAT))
    rng = np.random.default_rng(3)
    batch = rng.random((300, len(CAT))) < 0.15
    fixed, _ = rep.repair_many(batch)
    assert rep.valid(fixed).all()
    assert (fixed >= batch).all()  # repair only adds
    for row, out in zip(batch[:60], fixed[:60]):
        items, _ = rep.repair(tuple(CAT.names[j] for j in np.flatnonzero(row)))
        assert items == tuple(CAT.names[j] for j in np.flatnonzero(out))


# -- sampler ----------------------------------------------------------------------------------


def test_sampler_moments_match_mean_and_jittered_covariance():
    x = (np.random.default_rng(1).random((7, 12)) > 0.6).astype(float)
    x[:, [3, 8]] = 0  # two objects the memory never uses
    g = GaussianSampler(x, jitter=0.01)
    s = g.sample(200_000, np.random.default_rng(0))
    assert np.allclose(s.mean(axis=0), x.mean(axis=0), atol=0.01)
    support = (x > 0.5).any(axis=0)
    assert not support.all()  # the test needs a dimension the memory never uses
    assert np.allclose(np.cov(s, rowvar=False), np.cov(x, rowvar=False) + 0.01 * np.diag(support), atol=0.01)
    assert np.all(s[:, ~support] == 0)


def test_zero_jitter_stays_in_the_span_and_jitter_leaves_it():
    """paper-7 obeys cup + cereal = milk in every breakfast: so does every j=0 sample, not j>0."""
    lvs = Creator(preset("paper-7"), CAT).lvs
    m, c, k = CAT.index("milk"), CAT.index("cup"), CAT.index("cereal")
    assert np.all(lvs[:, c] + lvs[:, k] == lvs[:, m])
    rng = np.random.default_rng(0)
    exact = GaussianSampler(lvs, 0.0).sample(1000, rng)
    assert np.abs(exact[:, c] + exact[:, k] - exact[:, m]).max() < 1e-9
    never = [CAT.index(o) for o in ("coffee", "plate", "mug")]
    assert np.all(exact[:, never] == 0)
    jit = GaussianSampler(lvs, 0.3).sample(1000, rng)
    assert np.abs(jit[:, c] + jit[:, k] - jit[:, m]).max() > 0.1
    assert np.all(jit[:, never] == 0)  # even a large jitter brings in no object never taught


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf"), "x"])
def test_bad_jitter(bad):
    with pytest.raises(BreakfastError, match="jitter"):
        GaussianSampler(np.eye(3), bad)


def test_row_keys_identify_sets():
    s = np.random.default_rng(0).random((500, 25)) < 0.3
    keys = row_keys(s)
    assert len(np.unique(keys)) == len({r.tobytes() for r in s})
    wide = np.random.default_rng(0).random((50, 100)) < 0.3
    assert len(set(row_keys(wide))) == len({r.tobytes() for r in wide})


# -- surprise ---------------------------------------------------------------------------------


def test_surprise_same_seed_same_output_and_seeds_differ():
    memory = preset("paper-7")
    a = [s.to_json() for s in surprise(memory, CAT, seed=5, count=4)]
    b = [s.to_json() for s in surprise(memory, CAT, seed=5, count=4)]
    assert a == b
    firsts = {tuple(surprise(memory, CAT, seed=s)[0].items) for s in range(8)}
    assert len(firsts) > 1
    # the first of four is the single surprise of the same seed
    assert surprise(memory, CAT, seed=5)[0].to_json() == a[0]


@pytest.mark.parametrize("name", ["paper-7", "large-20", "unconventional-12"])
def test_surprises_are_new_valid_and_explained(name):
    memory = preset(name)
    g = learn_rules(memory, CAT)
    found = surprise(memory, CAT, seed=0, count=10)
    assert len({s.items for s in found}) == 10
    for s in found:
        assert s.items not in set(memory) and s.sampled not in set(memory)
        assert any(CAT.get(i).is_food for i in s.items)
        assert g.is_valid(s.items)
        assert set(s.sampled) | {a.item for a in s.added} == set(s.items)
        assert s.attempts >= 1
        assert set(s.to_json()) == {"items", "sampled", "added", "attempts"}


def test_surprise_with_one_or_no_breakfast():
    """One breakfast is treated as reproduce creativity treats it: nothing new is reachable."""
    with pytest.raises(BreakfastError, match="no new breakfast is reachable"):
        surprise([("milk", "cup")], CAT, seed=0)
    with pytest.raises(BreakfastError, match="no breakfasts"):
        surprise([], CAT, seed=0)


def test_surprise_says_at_once_when_nothing_new_is_reachable():
    """{milk,cup} and {milk,cup,banana}: milk needs a cup, banana needs milk and a cup; every
    valid set of these three objects is taught.  No jitter changes that."""
    memory = [("milk", "cup"), ("milk", "cup", "banana")]
    for jitter in (0.0, 0.01, 0.3):
        with pytest.raises(BreakfastError, match="no new breakfast is reachable from this memory"):
            surprise(memory, CAT, seed=0, jitter=jitter)
    with pytest.raises(BreakfastError, match="no new breakfast is reachable"):
        surprise([("milk", "cereal", "bowl", "spoon")], CAT, seed=0)  # one breakfast: never anything new


def test_surprise_gives_up_when_sampling_finds_nothing():
    """{apple, cup} is reachable, but the exact Gaussian (j = 0) of {milk,cup} and {apple} never leaves their line."""
    with pytest.raises(BreakfastError, match="no new breakfast found in 2000 samples"):
        surprise([("milk", "cup"), ("apple",)], CAT, seed=0, jitter=0.0, max_attempts=2000)
    assert surprise([("milk", "cup"), ("apple",)], CAT, seed=0, jitter=0.3)


def test_batch_outcomes_add_up():
    c = Creator(preset("large-20"), CAT)
    counts = c.run(500, np.random.default_rng(0)).counts()
    assert sum(counts[k] for k in ("same_as_memory", "no_food", "repaired_into_memory", "duplicates", "distinct_new")) == 500
    assert counts["invalid_repaired"] <= 500 - counts["same_as_memory"] - counts["no_food"]


def test_rules_scale_to_a_wide_catalog():
    """200 objects (over 64: the bytes path of row_keys), rules and repair still valid."""
    cat = synthetic_catalog([f"f{i}" for i in range(100)], [f"u{i}" for i in range(100)])
    rng = np.random.default_rng(0)
    memory = set()
    while len(memory) < 150:
        items = list(rng.choice(100, size=2, replace=False)) + list(100 + rng.choice(100, size=2, replace=False))
        memory.add(cat.canonical([cat.names[i] for i in items]))
    memory = sorted(memory)
    g = learn_rules(memory, cat)
    assert all(g.is_valid(m) for m in memory)
    found = surprise(memory, cat, seed=1, count=3)
    assert all(g.is_valid(s.items) and s.items not in memory for s in found)
