"""The paper's Tables I-III (its published figures) and ours computed from setup results.

A setup result is the dict of ``serve --sim --json``: ``{"breakfast", "items", "reason",
"correct", "objects": [{"item", "delivered", "pe", "me", "ge", "user_fetch", ...}],
"sim_seconds", "wall_seconds", "timing": {"wall_seconds", "cpu_seconds"}}``.  A run is the list
of one seed's days.
"""

from __future__ import annotations

from collections import defaultdict

# Table I: breakfast option -> (accuracy, STM picks, learning error), 15 runs on the Fetch.
PAPER_TABLE1 = {
    frozenset({"milk", "cup"}): ("2/3", 1, 0),
    frozenset({"milk", "cup", "banana"}): ("3/3", 0, 0),
    frozenset({"milk", "cereal", "spoon", "bowl"}): ("1/2", 1, 0),
    frozenset({"banana", "milk", "cereal", "spoon", "bowl"}): ("1/1", 0, 0),
    frozenset({"honey", "milk", "cereal", "spoon", "bowl"}): ("1/2", 0, 0),
    frozenset({"honey", "milk", "cup"}): ("1/2", 1, 0),
    frozenset({"apple", "orange", "banana"}): ("1/2", 0, 0),
}
PAPER_CORRECT = "10/15"
# Table II: graspable object -> (PE, ME, GE) over its occurrences in the 15 runs.
PAPER_TABLE2 = {
    "milk": ("1/12", "1/12", "0"),
    "cup": ("2/8", "2/8", "0"),
    "cereal": ("0", "1/5", "0"),
    "apple": ("0", "0", "0"),
    "orange": ("1/2", "0", "1/2"),
    "honey": ("1/4", "2/4", "0"),
}
# Table III: the five surprises the robot created and set up: (items, valid, LE, PE, ME).
PAPER_TABLE3 = [
    ("milk, banana, honey, cup", "Yes", 0, "1/1", "1/1"),
    ("apple, milk, cereal, spoon, bowl", "Yes", 0, "0", "1/1"),
    ("apple, honey, milk, cereal, spoon, bowl", "Yes", 0, "1/1", "1/1"),
    ("milk, cereal, bowl, cup, spoon", "Yes", 0, "0", "0"),
    ("apple, milk, banana, orange, cup", "Yes", 0, "0", "0"),
]
PAPER_SECONDS_PER_SETUP = 240.0  # "on average ~4 minutes" on the real robot


def ratio(n: int, d: int) -> str:
    return f"{n}/{d}" if d else "-"


def table1(runs: list[list[dict]], breakfasts, learning_errors: dict[str, int] | None = None, teach_trials: int = 0):
    """Per taught breakfast: correct/chosen, STM picks, LE (over all seeds), with the paper's row."""
    chosen, correct, by_stm = defaultdict(int), defaultdict(int), defaultdict(int)
    for run in runs:
        for day in run:
            chosen[day["breakfast"]] += 1
            correct[day["breakfast"]] += bool(day["correct"])
            by_stm[day["breakfast"]] += day["reason"] == "least-eaten"
    rows = []
    for b in breakfasts:
        paper = PAPER_TABLE1.get(frozenset(b.items), ("-", "-", "-"))
        le = (learning_errors or {}).get(b.name)
        rows.append(
            {
                "breakfast": b.name,
                "items": list(b.items),
                "accuracy": ratio(correct[b.name], chosen[b.name]),
                "chosen": chosen[b.name],
                "correct": correct[b.name],
                "stm": by_stm[b.name],
                "learning_error": None if le is None else ratio(le, teach_trials),
                "paper": {"accuracy": paper[0], "stm": paper[1], "learning_error": paper[2]},
            }
        )
    return rows


def table2(runs: list[list[dict]], catalog) -> list[dict]:
    """Per graspable object that occurred: PE, ME, GE over its occurrences, with the paper's row."""
    seen, pe, me, ge = defaultdict(int), defaultdict(int), defaultdict(int), defaultdict(int)
    for run in runs:
        for day in run:
            for obj in day["objects"]:
                if obj.get("user_fetch"):
                    continue
                name = obj["item"]
                seen[name] += 1
                pe[name] += bool(obj["pe"])
                me[name] += bool(obj["me"])
                ge[name] += bool(obj["ge"])
    order = {n: i for i, n in enumerate(catalog.names)}
    rows = []
    for name in sorted(seen, key=order.get):
        paper = PAPER_TABLE2.get(name, ("-", "-", "-"))
        rows.append(
            {
                "object": name,
                "occurrences": seen[name],
                "pe": ratio(pe[name], seen[name]),
                "me": ratio(me[name], seen[name]),
                "ge": ratio(ge[name], seen[name]),
                "paper": {"pe": paper[0], "me": paper[1], "ge": paper[2]},
            }
        )
    return rows


def setup_accuracy(runs: list[list[dict]]) -> dict:
    per_seed = [sum(bool(d["correct"]) for d in run) for run in runs]
    days = [len(run) for run in runs]
    return {
        "per_seed": [ratio(c, n) for c, n in zip(per_seed, days)],
        "mean_correct": sum(per_seed) / len(per_seed) if per_seed else 0.0,
        "days": days[0] if days else 0,
        "paper": PAPER_CORRECT,
    }


NOT_SIMULATED = ("the user's fetches of what the robot cannot grasp (instant here) and the robot's computing "
                 "while it stands still (perception, planning: physics waits for them)")


def timing(runs: list[list[dict]]) -> dict:
    wall = sorted(d["wall_seconds"] for run in runs for d in run)
    sim = sorted(d["sim_seconds"] for run in runs for d in run)
    # a setup's compute in CPU seconds (its thread and its hardware's): comparable between
    # runs on a loaded machine, where wall seconds also count other people's work
    cpu = sorted(c for run in runs for d in run if (c := d.get("timing", {}).get("cpu_seconds")) is not None)
    mid = lambda xs: xs[len(xs) // 2] if xs else 0.0  # noqa: E731
    return {
        "median_wall_seconds": mid(wall),
        "cpu_seconds": round(sum(cpu), 2),
        "median_cpu_seconds": mid(cpu),
        "median_sim_seconds": mid(sim),
        "paper_seconds": PAPER_SECONDS_PER_SETUP,
        # the robot's speed against the paper's Fetch: simulated seconds against its ~240 s of
        # real time (wall seconds are compute cost, not robot time, and are not compared)
        "speedup_vs_paper": PAPER_SECONDS_PER_SETUP / mid(sim) if sim and mid(sim) > 0 else None,
        "not_in_simulated_time": NOT_SIMULATED,
    }


def table3(surprises: list[dict]) -> list[dict]:
    """Executed surprises: items, valid under the graph, LE (none: never taught), PE and ME counts."""
    rows = []
    for i, s in enumerate(surprises):
        robot = [o for o in s["objects"] if not o.get("user_fetch")]
        paper = PAPER_TABLE3[i] if i < len(PAPER_TABLE3) else None
        rows.append(
            {
                "items": list(s["items"]),
                "valid": bool(s["valid"]),
                "repaired": bool(s.get("added")),
                "learning_error": 0,
                "pe": ratio(sum(bool(o["pe"]) for o in robot), len(robot)),
                "me": ratio(sum(bool(o["me"]) for o in robot), len(robot)),
                "correct": bool(s["correct"]),
                "paper": None
                if paper is None
                else {"items": paper[0], "valid": paper[1], "learning_error": paper[2], "pe": paper[3], "me": paper[4]},
            }
        )
    return rows
