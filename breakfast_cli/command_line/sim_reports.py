"""What the --sim protocol and the robot tables print beside their numbers: the robot and
household they ran with, the time lines, the protocol's day log, a written shard's note.
Shared by `simulate-days --sim`, `reproduce table1|table2|table3|all` and `reproduce merge`.
"""

from __future__ import annotations

from breakfast_cli.base.text import every, plural
from breakfast_cli.command_line.support import console, emit_json


def robot_labels(state, config=None) -> dict:
    """The robot and household a run was made with (from its config when there is one: merged shards)."""
    from breakfast_cli.sessions.app_state import DEFAULT_SETUP

    options = {**DEFAULT_SETUP, **(config.setup_options if config is not None else state.setup_options)}
    return {"robot": options["robot"], "household": state.household, "recovery": options["recovery"]}


def timing_lines(timing) -> list[str]:
    """Robot time against the paper's robot time; wall time as what it is, compute cost."""
    speed = f", {timing['speedup_vs_paper']:.1f}x the paper's pace" if timing.get("speedup_vs_paper") else ""
    return [
        f"median robot time per setup: {timing['median_sim_seconds']:.0f} simulated s (the paper's Fetch: about "
        f"{timing['paper_seconds']:.0f} s{speed}); simulated time leaves out "
        + timing.get("not_in_simulated_time", "the user's fetches"),
        f"compute cost: {timing['median_wall_seconds']:.1f} wall s per setup (median)"
        + (f", {timing['median_cpu_seconds']:.1f} CPU s (median; {timing['cpu_seconds']:.0f} CPU s in all)"
           if timing.get("cpu_seconds") else ""),
    ]


def sim_protocol_doc(plan, results, state) -> dict:
    """simulate-days --sim's JSON from a plan's results (one run, or merged shards)."""
    from breakfast_cli.experiments import paper_tables as pt
    from breakfast_cli.experiments.days import summary
    from breakfast_cli.experiments.robot_runs import protocol_runs
    from breakfast_cli.port.outcome import sum_contacts

    seeds = plan.config.seeds
    runs = protocol_runs(plan, results)
    names = [b["name"] for b in plan.config.breakfasts]
    doc = {
        "runs": [{"seed": s, "days": run, "summary": summary(run, names),
                  "contacts": sum_contacts(d.get("contacts") for d in run),
                  "silent_failures": silent_failures([run])} for s, run in zip(seeds, runs)],
        "accuracy": pt.setup_accuracy(runs),
        "contacts": sum_contacts(d.get("contacts") for run in runs for d in run),
        "objects": pt.table2(runs, state.catalog),
        "timing": pt.timing(runs),
        "silent_failures": silent_failures(runs),
        # every seed runs in a temporary store of its own: --home ($BREAKFAST_HOME) is read, never written
        "store": {"mode": "copy" if state.home_given else "temporary",
                  "home": str(state.home) if state.home_given else None},
        **robot_labels(state, plan.config),
    }
    if len(seeds) == 1:
        doc["days"], doc["summary"] = runs[0], doc["runs"][0]["summary"]
    return doc


def silent_failures(runs) -> dict:
    """Objects the robot failed to deliver and believed delivered (`silent`), beside all the
    objects it failed to deliver (the user's fetches are never failures of the robot's)."""
    objs = [o for run in runs for d in run for o in d["objects"] if not o.get("user_fetch")]
    failed = [o for o in objs if not o["delivered"]]
    silent = sum(1 for o in failed if o.get("silent"))
    return {"silent": silent, "failed_objects": len(failed),
            "share": round(silent / len(failed), 4) if failed else 0.0}


def print_shard_written(summary: dict, json_out: bool) -> None:
    if json_out:
        emit_json(summary)
        return
    console().print(f"shard {summary['shard']}: {summary['tasks']} of {summary['of']} tasks, written to {summary['out']} "
                    "(merge the shards with `breakfast reproduce merge SHARD.json ... --out DIR`)")


def print_sim_protocol(doc, days, stm_every, k) -> None:
    from rich.table import Table

    out = console()
    for run in doc["runs"]:
        log = Table(title=f"seed {run['seed']}: {plural(days, 'day')}, STM {every(stm_every)}, k = {k}")
        for col in ("day", "breakfast", "chosen by", "result", "failed objects"):
            log.add_column(col)
        for d in run["days"]:
            failed = [f"{o['item']} ({'/'.join(e.upper() for e in ('pe', 'me', 'ge') if o[e])})"
                      for o in d["objects"] if not o["user_fetch"] and (o["me"] or o["pe"] or o["ge"])]
            log.add_row(str(d["day"]), d["breakfast"], "STM" if d["reason"] == "least-eaten" else "user",
                        "[green]correct[/green]" if d["correct"] else "[red]incorrect[/red]", ", ".join(failed))
        out.print(log)
    acc = doc["accuracy"]
    objects = Table(title="per-object errors over all seeds (paper's Table II beside)")
    for col in ("object", "PE", "ME", "GE", "paper PE", "paper ME", "paper GE"):
        objects.add_column(col)
    for r in doc["objects"]:
        p = r["paper"]
        objects.add_row(r["object"], r["pe"], r["me"], r["ge"], p["pe"], p["me"], p["ge"])
    out.print(objects)
    out.print(f"correct setups per seed: {', '.join(acc['per_seed'])} (mean {acc['mean_correct']:.1f}/{acc['days']}; "
              f"paper {acc['paper']})")
    sf = doc.get("silent_failures")
    if sf is not None:
        out.print(f"silent failures (not delivered, yet believed delivered): {sf['silent']} of "
                  f"{sf['failed_objects']} failed objects")
    for line in timing_lines(doc["timing"]):
        out.print(line)
