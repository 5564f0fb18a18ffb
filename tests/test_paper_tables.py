from breakfast_cli.experiments import paper_tables as pt
from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.house.resources import preset_path
from breakfast_cli.memory.episodic import load_preset


def obj(item, pe=False, me=False, ge=False, user=False):
    return {"item": item, "delivered": not me and not user, "pe": pe, "me": me, "ge": ge, "user_fetch": user}


def day(name, items, reason, objects):
    correct = all(not o["me"] for o in objects if not o["user_fetch"])
    return {"breakfast": name, "items": items, "reason": reason, "correct": correct, "objects": objects,
            "sim_seconds": 30.0, "wall_seconds": 5.0}


def test_paper_table_one_sums_to_its_text():
    chosen = sum(int(a.split("/")[1]) for a, _, _ in pt.PAPER_TABLE1.values())
    correct = sum(int(a.split("/")[0]) for a, _, _ in pt.PAPER_TABLE1.values())
    assert (correct, chosen) == (10, 15) and pt.PAPER_CORRECT == "10/15"
    assert sum(stm for _, stm, _ in pt.PAPER_TABLE1.values()) == 3


def test_tables_count_our_outcomes():
    cat = load_catalog()
    memory = load_preset(preset_path("paper-7"), cat)
    runs = [
        [
            day("milk-in-a-cup", ["milk", "cup"], "requested", [obj("milk"), obj("cup", pe=True, me=True)]),
            day("milk-in-a-cup", ["milk", "cup"], "least-eaten", [obj("milk"), obj("cup")]),
            day("fruit-plate", ["apple", "orange", "banana"], "requested",
                [obj("apple"), obj("orange", ge=True, me=True), obj("banana", user=True)]),
        ]
    ]
    t1 = {r["breakfast"]: r for r in pt.table1(runs, memory, {"milk-in-a-cup": 0}, teach_trials=1)}
    assert t1["milk-in-a-cup"]["accuracy"] == "1/2" and t1["milk-in-a-cup"]["stm"] == 1
    assert t1["milk-in-a-cup"]["paper"]["accuracy"] == "2/3"
    assert t1["milk-in-a-cup"]["learning_error"] == "0/1"
    assert t1["fruit-plate"]["accuracy"] == "0/1" and t1["honey-milk"]["accuracy"] == "-"
    t2 = {r["object"]: r for r in pt.table2(runs, cat)}
    assert "banana" not in t2  # user-fetched objects are not the robot's errors
    assert t2["cup"]["pe"] == "1/2" and t2["cup"]["me"] == "1/2" and t2["cup"]["ge"] == "0/2"
    assert t2["orange"]["ge"] == "1/1" and t2["orange"]["paper"]["ge"] == "1/2"
    acc = pt.setup_accuracy(runs)
    assert acc["per_seed"] == ["1/3"] and acc["paper"] == "10/15"
    # the robot's pace against the paper's Fetch is simulated time against its ~240 s; wall time
    # (5 s here) is compute cost and is not set against a real robot's real time
    assert pt.timing(runs)["speedup_vs_paper"] == 240.0 / 30.0
