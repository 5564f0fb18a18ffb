"""CLI: surprise, graph, reproduce creativity | creativity-sweep | creativity-loo (contracts and bad input)."""

from __future__ import annotations

import json

import pytest

from conftest import snapshot

from breakfast_cli.creativity import learn_rules
from breakfast_cli.house.catalog import load_catalog

CAT = load_catalog()


def memory_items(run):
    return {tuple(b["items"]) for b in run.json("memory", "list")}


def test_surprise_json_contract(run, taught):
    doc = run.json("surprise", "--seed", "3")
    assert set(doc) == {"items", "sampled", "added", "attempts"}
    assert isinstance(doc["attempts"], int) and doc["attempts"] >= 1
    assert tuple(doc["items"]) not in memory_items(run)
    assert all(set(a) == {"item", "for", "rule"} for a in doc["added"])
    assert set(doc["sampled"]) | {a["item"] for a in doc["added"]} == set(doc["items"])


def test_surprise_count_gives_a_list_of_distinct_new_valid(run, taught):
    docs = run.json("surprise", "--seed", "1", "--count", "5")
    assert isinstance(docs, list) and len(docs) == 5
    items = [tuple(d["items"]) for d in docs]
    memory = memory_items(run)
    graph = learn_rules(sorted(memory), CAT)
    assert len(set(items)) == 5 and not set(items) & memory
    assert all(graph.is_valid(i) for i in items)


def test_surprise_same_seed_same_output(run, taught):
    a = run("surprise", "--seed", "11", "--count", "3", "--explain").stdout
    b = run("surprise", "--seed", "11", "--count", "3", "--explain").stdout
    assert a == b and "sampled pseudo-LV" in a


def test_surprise_only_remembers_its_proposal(run, taught):
    before = snapshot(taught)
    run("surprise", "--seed", "0", "--count", "3")
    after = snapshot(taught)
    assert set(after) == set(before) | {"surprises.json"}  # memory and STM untouched (issue 11: the proposal is kept)
    assert {k: v for k, v in after.items() if k != "surprises.json"} == before


def test_surprise_explain_names_the_rule(run, taught):
    # find a seed whose surprise needed a repair, then check the explanation shows it
    for seed in range(40):
        doc = run.json("surprise", "--seed", seed)
        if doc["added"]:
            out = run("surprise", "--seed", seed, "--explain").stdout
            a = doc["added"][0]
            assert f"added {a['item']} for {a['for']}: {a['rule']}" in out
            return
    pytest.fail("no seed in 0..39 needed a repair")


def test_graph_json_contract(run, taught):
    doc = run.json("graph")
    assert set(doc) == {"foods"}
    assert doc["foods"]["milk"] == {"utensils": [["cup"], ["bowl", "spoon"]], "foods": None}
    assert doc["foods"]["cereal"]["utensils"] == [["bowl", "spoon"]]
    for rule in doc["foods"].values():
        assert set(rule) == {"utensils", "foods"}
        for v in rule.values():
            assert v is None or (isinstance(v, list) and all(isinstance(c, list) and c for c in v))
    assert json.loads(run("graph", "--format", "json").stdout) == doc


def test_graph_unconventional(run):
    run("teach", "--from-file", "unconventional-12")
    assert run.json("graph")["foods"]["cereal"] == {"utensils": [["bowl"]], "foods": None}


def test_graph_text_dot_png(run, taught, tmp_path):
    text = run("graph").stdout
    assert "milk" in text and "{cup} or {bowl, spoon}" in text
    dot = run("graph", "--format", "dot").stdout
    assert dot.startswith("digraph knowledge_graph {") and '"milk" -> "milk/utensils/1"' in dot
    png = tmp_path / "g.png"
    run("graph", "--format", "png", "--out", png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = tmp_path / "g.dot"
    run("graph", "--format", "dot", "--out", out)
    assert out.read_text() == dot


def test_graph_of_empty_memory(run):
    assert run.json("graph") == {"foods": {}}
    assert "no rules yet" in run("graph").stdout


def test_reproduce_creativity_json_contract(run):
    docs = run.json("reproduce", "creativity", "--preset", "paper-7", "--preset", "large-20", "--seeds", "0..2")
    assert [d["preset"] for d in docs] == ["paper-7", "large-20"]
    assert [d["samples"] for d in docs] == [50, 200]
    for d in docs:
        assert [r["seed"] for r in d["runs"]] == [0, 1, 2]
        for r in d["runs"]:
            assert {"seed", "same_as_memory", "invalid_repaired", "duplicates", "distinct_new"} <= set(r)
            total = r["same_as_memory"] + r["no_food"] + r["repaired_into_memory"] + r["duplicates"] + r["distinct_new"]
            assert total == d["samples"]
    again = run.json("reproduce", "creativity", "--preset", "paper-7", "--seeds", "0..2")
    assert again[0] == docs[0]


def test_reproduce_creativity_table_shows_paper_beside_ours(run):
    out = run("reproduce", "creativity", "--preset", "all", "--seeds", "0..1").stdout
    for text in ("paper-7", "large-20", "unconventional-12", "[27]", "[113]", "[99]", "[25]"):
        assert text in out


def test_reproduce_uses_memory_of_the_preset_not_the_home(run, taught):
    docs = run.json("reproduce", "creativity", "--preset", "unconventional-12", "--samples", "20", "--seeds", "4")
    assert docs[0]["samples"] == 20 and len(docs[0]["runs"]) == 1


def test_sweep_and_loo(run, tmp_path):
    png = tmp_path / "sweep.png"
    docs = run.json(
        "reproduce", "creativity-sweep", "--preset", "paper-7", "--jitters", "0,0.3", "--seeds", "0..1", "--plot", png
    )
    rows = docs["presets"][0]["rows"]
    assert docs["choice"]["one_se"] in (0.0, 0.3)
    assert [r["jitter"] for r in rows] == [0.0, 0.3]
    assert png.read_bytes()[:4] == b"\x89PNG"
    # a large jitter makes the samples stray from memory: fewer exact re-creations
    assert rows[1]["same_as_memory_rate"] < rows[0]["same_as_memory_rate"]
    loo = run.json("reproduce", "creativity-loo", "--preset", "paper-7", "--seeds", "0..1")
    assert len(loo[0]["breakfasts"]) == 7 and 0 <= loo[0]["recall"] <= 1
    assert "leave-one-out" in run("reproduce", "creativity-loo", "--preset", "paper-7", "--seeds", "0").stdout


BAD = [
    (["surprise", "--count", "0"], "--count"),
    (["surprise", "--jitter", "-1"], "--jitter"),
    (["surprise", "--jitter", "nan"], "--jitter"),
    (["graph", "--format", "svg"], "--format must be one of"),
    (["graph", "--format", "png"], "needs --out"),
    (["graph", "--format", "png", "--out", "/no/such/dir/g.png"], "does not exist"),
    (["reproduce", "creativity", "--preset", "nope"], "unknown preset"),
    (["reproduce", "creativity", "--seeds", "5..1"], "seeds must look like"),
    (["reproduce", "creativity", "--seeds", "x"], "seeds must look like"),
    (["reproduce", "creativity", "--samples", "0"], "--samples"),
    (["reproduce", "creativity", "--jitter", "-0.5"], "--jitter"),
    (["reproduce", "creativity-sweep", "--jitters", "a,b"], "--jitter"),
    (["reproduce", "creativity-sweep", "--jitters", "0,,1"], "--jitters"),
    (["reproduce", "creativity-sweep", "--plot", "/no/such/dir/s.png"], "does not exist"),
    (["reproduce", "creativity-loo", "--samples", "-3"], "--samples"),
]


@pytest.mark.parametrize("args, message", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_is_one_line_exit_2(run, taught, args, message):
    before = snapshot(taught)
    result = run(*args, code=2)
    assert message in result.stderr
    assert snapshot(taught) == before


def test_surprise_with_nothing_or_one_breakfast_taught(run, home):
    assert "no breakfasts are taught" in run("surprise", code=2).stderr
    run("teach", "only", "--items", "milk,cup")
    assert "no new breakfast is reachable from this memory" in run("surprise", "--seed", "0", code=2).stderr


def test_surprise_when_nothing_new_can_be_found(run, home):
    run("teach", "a", "--items", "milk,cup")
    run("teach", "b", "--items", "apple")
    # {apple, cup} and {milk, cup, apple} are valid and new, but the exact Gaussian (j = 0) never leaves
    # the line through the two taught sets
    err = run("surprise", "--seed", "0", "--jitter", "0", code=2).stderr
    assert "no new breakfast found in 20000 samples" in err
    run("teach", "c", "--items", "milk,cup,banana")
    assert "no new breakfast is reachable" not in run("surprise", "--seed", "0", code=0).stderr


def test_loo_needs_three_breakfasts(run, tmp_path):
    f = tmp_path / "two.yaml"
    f.write_text("schema_version: 1\nbreakfasts:\n  - {name: a, items: [milk, cup]}\n  - {name: b, items: [apple]}\n")
    assert "at least 3" in run("reproduce", "creativity-loo", "--preset", f, code=2).stderr


def test_markdown_table_for_reports(run):
    from breakfast_cli.experiments.creativity import markdown_table

    docs = run.json("reproduce", "creativity", "--preset", "paper-7", "--seeds", "0..1")
    md = markdown_table(docs)
    assert md.startswith("| per run | paper-7, N=50 |")
    assert "**[27]**" in md and "no food (not in paper)" in md
    assert len(md.strip().splitlines()) == 2 + 6
