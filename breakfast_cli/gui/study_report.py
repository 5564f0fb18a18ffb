"""A study's report from its logs: `breakfast study report LOG... --out DIR`.

    sessions = read_logs([Path("study/P01/gui_log.jsonl"), ...])   # checked, before any writing
    written = write_report(sessions, Path("report"))

DIR gets

* ``actions.csv``: one row per action (teach, bring, surprise, surprise-bring, accept,
  reject, forget) with its outcome: participant, session, condition, the time it was asked
  and how long it took, ok/status/error, the breakfast, how it was chosen, the day, correct,
  PE/ME/GE counts, the replay;
* ``participants.csv``: one row per participant: sessions, setups (robot runs), correct
  setups and accuracy, objects with a PE, ME and GE, surprises proposed, accepted and
  rejected, actions refused, time at the page and the median setup time;
* ``accuracy.png``, ``errors.png``, ``times.png``: plots of those (matplotlib, the gui extra);
* ``report.md``: the summary table and links to all of the above.

A log line that is not JSON, or lacks the fields every line has, is one line naming the file
and the line number (exit 2); nothing is written then.
"""

from __future__ import annotations

import csv
import io
import json
import statistics
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

ACTIONS = ("teach", "bring", "surprise", "surprise-bring", "accept", "reject", "forget")
RUNS = ("bring", "surprise-bring")
REQUIRED = ("time", "finished", "action", "inputs", "outcome")
MAX_LOG = 64 * 1024 * 1024  # a session of hours is a few MB
ACTION_COLUMNS = ["participant", "session", "condition", "seq", "time", "seconds", "action", "ok", "status", "error",
                  "name", "items", "breakfast", "reason", "day", "correct", "objects", "pe", "me", "ge", "record",
                  "log"]
PARTICIPANT_COLUMNS = ["participant", "conditions", "sessions", "actions", "refused", "brings", "setups", "correct", "accuracy",
                       "pe", "me", "ge", "surprises", "accepted", "rejected", "taught", "minutes_at_page",
                       "median_setup_s"]


@dataclass
class Participant:
    name: str
    conditions: set = field(default_factory=set)
    sessions: set = field(default_factory=set)
    rows: list = field(default_factory=list)  # actions.csv rows of this participant
    first: datetime | None = None
    last: datetime | None = None


def _stamp(text, where: str) -> datetime:
    try:
        return datetime.fromisoformat(str(text))
    except ValueError:
        raise BreakfastError(f"{where}: '{str(text)[:40]}' is not an ISO 8601 time") from None


def read_logs(paths: list[Path]) -> list[dict]:
    """Every line of every log, checked (one line per fault naming the file and line)."""
    if not paths:
        raise BreakfastError("give at least one study log (gui_log.jsonl)")
    lines: list[dict] = []
    for path in paths:
        path = Path(path)
        try:
            if path.is_dir():
                raise BreakfastError(f"{path} is a directory; give its gui_log.jsonl")
            if path.stat().st_size > MAX_LOG:
                raise BreakfastError(f"{path}: over {MAX_LOG // 2**20} MB; is it a study log?")
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise BreakfastError(f"{path}: {exc.strerror or exc}") from None
        except UnicodeDecodeError:
            raise BreakfastError(f"{path}: not UTF-8 text; is it a study log?") from None
        for n, raw in enumerate(text.splitlines(), 1):
            if not raw.strip():
                continue
            where = f"{path} line {n}"
            try:
                doc = json.loads(raw)
            except ValueError:
                raise BreakfastError(f"{where}: not JSON") from None
            if not isinstance(doc, dict) or any(k not in doc for k in REQUIRED):
                raise BreakfastError(f"{where}: a study log line needs {', '.join(REQUIRED)}")
            if not isinstance(doc["outcome"], dict) or not isinstance(doc["inputs"], dict):
                raise BreakfastError(f"{where}: inputs and outcome must be JSON objects")
            doc["_time"] = _stamp(doc["time"], where)
            doc["_finished"] = _stamp(doc["finished"], where)
            doc["_log"] = f"{path}:{n}"
            lines.append(doc)
    return lines


def action_row(e: dict) -> dict:
    out = e["outcome"]
    objects = out.get("objects") or []
    record = out.get("record") or {}
    return {
        "participant": e.get("participant") or "", "session": e.get("session") or "", "condition": e.get("condition") or "",
        "seq": e.get("seq", ""), "time": e["time"],
        "seconds": round((e["_finished"] - e["_time"]).total_seconds(), 3),
        "action": e["action"], "ok": bool(out.get("ok")), "status": out.get("status", ""), "error": out.get("error", ""),
        "name": e["inputs"].get("name") or out.get("name") or "",
        "items": ",".join(out.get("items") or e["inputs"].get("items") or []),
        "breakfast": out.get("breakfast", ""), "reason": out.get("reason", ""), "day": out.get("day", ""),
        "correct": "" if "correct" not in out else bool(out["correct"]), "objects": len(objects),
        "pe": sum(bool(o.get("pe")) for o in objects), "me": sum(bool(o.get("me")) for o in objects),
        "ge": sum(bool(o.get("ge")) for o in objects),
        "record": record.get("path", "") if isinstance(record, dict) else "", "log": e["_log"],
    }


def summarise(lines: list[dict]) -> tuple[list[dict], list[dict]]:
    """(actions.csv rows in time order, participants.csv rows by participant)."""
    people: dict[str, Participant] = {}
    rows = []
    for e in sorted(lines, key=lambda e: (e["_time"], e.get("seq", 0))):
        who = e.get("participant") or "(none)"
        p = people.setdefault(who, Participant(who))
        if e.get("session"):
            p.sessions.add(e["session"])
        if e.get("condition"):
            p.conditions.add(e["condition"])
        p.first = min(p.first or e["_time"], e["_time"])
        p.last = max(p.last or e["_finished"], e["_finished"])
        if e["action"] in ACTIONS:
            row = action_row(e)
            rows.append(row)
            p.rows.append(row)
    summary = []
    for name in sorted(people):
        p = people[name]
        setups = [r for r in p.rows if r["action"] in RUNS and r["ok"] and r["correct"] != ""]
        correct = sum(1 for r in setups if r["correct"] is True)
        ok = [r for r in p.rows if r["ok"]]
        summary.append({
            "participant": name, "conditions": ",".join(sorted(p.conditions)), "sessions": len(p.sessions),
            "actions": len(p.rows), "refused": len(p.rows) - len(ok),
            "brings": sum(1 for r in ok if r["action"] in RUNS), "setups": len(setups), "correct": correct,
            "accuracy": round(correct / len(setups), 3) if setups else "",
            "pe": sum(r["pe"] for r in setups), "me": sum(r["me"] for r in setups), "ge": sum(r["ge"] for r in setups),
            "surprises": sum(1 for r in ok if r["action"] == "surprise"),
            "accepted": sum(1 for r in ok if r["action"] == "accept"),
            "rejected": sum(1 for r in ok if r["action"] == "reject"),
            "taught": sum(1 for r in ok if r["action"] == "teach"),
            "minutes_at_page": round((p.last - p.first).total_seconds() / 60, 2) if p.first else 0,
            "median_setup_s": round(statistics.median(r["seconds"] for r in setups), 2) if setups else "",
        })
    return rows, summary


def _csv(rows: list[dict], columns: list[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, columns, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def require_matplotlib():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise BreakfastError("study report's plots need matplotlib: pip install 'breakfast-cli[gui]'") from None
    return plt


def _plots(plt, rows: list[dict], summary: list[dict], where: Path) -> list[str]:
    from breakfast_cli.base.outputs import save_figure

    names = [s["participant"] for s in summary]
    x = range(len(names))
    made = []

    fig, ax = plt.subplots(figsize=(max(4, 1.2 * len(names) + 2), 3.2))
    acc = [s["accuracy"] if s["accuracy"] != "" else 0 for s in summary]
    ax.bar(x, acc, color="#0b4a8f")
    for i, s in enumerate(summary):
        ax.text(i, acc[i] + 0.02, f"{s['correct']}/{s['setups']}", ha="center", fontsize=9)
    ax.set_xticks(list(x), names)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("setups set correctly")
    ax.set_title("Accuracy per participant")
    fig.tight_layout()
    save_figure(fig, where / "accuracy.png", "--out")
    plt.close(fig)
    made.append("accuracy.png")

    fig, ax = plt.subplots(figsize=(max(4, 1.2 * len(names) + 2), 3.2))
    bottom = [0] * len(names)
    for key, colour in (("pe", "#e8a400"), ("me", "#8f1010"), ("ge", "#5a5a5a")):
        vals = [s[key] for s in summary]
        ax.bar(x, vals, bottom=bottom, label=key.upper(), color=colour)
        bottom = [b + v for b, v in zip(bottom, vals)]
    ax.set_xticks(list(x), names)
    ax.set_ylabel("objects")
    ax.set_title("Perception, manipulation and grasp errors")
    ax.legend(frameon=False)
    fig.tight_layout()
    save_figure(fig, where / "errors.png", "--out")
    plt.close(fig)
    made.append("errors.png")

    fig, ax = plt.subplots(figsize=(max(4, 1.2 * len(names) + 2), 3.2))
    data = [[r["seconds"] for r in rows if r["participant"] == (n if n != "(none)" else "") and r["action"] in RUNS
             and r["ok"]] for n in names]
    for i, d in enumerate(data):
        ax.scatter([i] * len(d), d, color="#0b4a8f", alpha=0.8)
        if d:
            ax.hlines(statistics.median(d), i - 0.3, i + 0.3, color="#111")
    ax.set_xticks(list(x), names)
    ax.set_ylabel("wall seconds")
    ax.set_title("Time per setup (line: median)")
    fig.tight_layout()
    save_figure(fig, where / "times.png", "--out")
    plt.close(fig)
    made.append("times.png")
    return made


def report_md(summary: list[dict], rows: list[dict], plots: list[str], logs: list[Path]) -> str:
    cols = ["participant", "conditions", "sessions", "setups", "accuracy", "pe", "me", "ge", "surprises", "accepted",
            "rejected", "minutes_at_page", "median_setup_s"]
    out = ["# Study report", "",
           f"{len(summary)} participant(s), {len(rows)} action(s), from {len(logs)} log(s): "
           + ", ".join(f"`{p}`" for p in logs) + ".", "",
           "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for s in summary:
        out.append("| " + " | ".join(str(s[c]) for c in cols) + " |")
    out += ["", "Setups are the robot's runs (Bring, and a surprise's Bring) that were scored; accuracy is the share "
            "set correctly; PE/ME/GE count objects with a perception, manipulation or grasp error.", "",
            "- [actions.csv](actions.csv): every action with its outcome, one row each",
            "- [participants.csv](participants.csv): the table above", ""]
    for p in plots:
        out += [f"![{p[:-4]}]({p})", ""]
    replays = [r for r in rows if r["record"]]
    if replays:
        out += ["## Replays", ""] + [f"- {r['participant']} {r['action']} #{r['seq']}: `{r['record']}`" for r in replays] + [""]
    return "\n".join(out)


def write_report(lines: list[dict], out: Path, logs: list[Path]) -> dict:
    from breakfast_cli.base.outputs import staged_dir

    plt = require_matplotlib()
    rows, summary = summarise(lines)
    with staged_dir(out, "--out") as tmp:
        (tmp / "actions.csv").write_text(_csv(rows, ACTION_COLUMNS), encoding="utf-8")
        (tmp / "participants.csv").write_text(_csv(summary, PARTICIPANT_COLUMNS), encoding="utf-8")
        plots = _plots(plt, rows, summary, tmp)
        (tmp / "report.md").write_text(report_md(summary, rows, plots, logs) + "\n", encoding="utf-8")
    files = ["actions.csv", "participants.csv", *plots, "report.md"]
    return {"out": str(out), "files": files, "participants": summary, "actions": len(rows)}
