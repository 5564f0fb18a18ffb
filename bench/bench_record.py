"""Benchmark: what `--record` costs a setup (wall and CPU seconds, messages, file size).

    .venv/bin/python bench/bench_record.py [--setups 4] [--seed 0] [--json]

The same seeded setups run without and with an MCAP recording, one after the other in an
order that alternates from seed to seed (a noisy, shared machine slows both alike).  Reported:
the median wall and CPU seconds per setup, the median of the paired differences (the
recording's cost), messages and file size per setup, the uncompressed bytes per topic summed
over all setups (what the file is made of; the file is zstd-compressed in chunks), and
whether the outcome (the JSON without its timings and the "record" key) was the same as
without the recording.  Needs breakfast-cli[record].
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

BREAKFASTS = [["milk", "cup"], ["juice", "glass"], ["cereal", "bowl"], ["coffee", "mug"]]


def _outcome(doc) -> str:
    """The outcome without its timings (wall, CPU) and the recording's own facts."""
    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items() if k not in ("wall_seconds", "cpu_seconds", "record")}
        return [strip(v) for v in d] if isinstance(d, list) else d

    return json.dumps(strip(doc), sort_keys=True)


def _topic_bytes(path: Path) -> dict[str, int]:
    from mcap.reader import make_reader

    sizes: dict[str, int] = {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            sizes[channel.topic] = sizes.get(channel.topic, 0) + len(message.data)
    return sizes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import default_detector, run_setup

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    rows = {"none": [], "record": []}
    topics: dict[str, int] = {}
    with tempfile.TemporaryDirectory(prefix="bench-record-") as tmp:
        for k in range(args.setups):
            seed = args.seed + k
            items = BREAKFASTS[k % len(BREAKFASTS)]
            for v in (["none", "record"] if k % 2 == 0 else ["record", "none"]):
                path = Path(tmp) / f"seed-{seed}.mcap" if v == "record" else None
                w0, c0 = time.monotonic(), time.process_time()
                doc = setup_outcome(lambda observers: run_setup(items, seed=seed, catalog=catalog, scene=scene,
                                                                detect=detect, observers=observers), path)
                wall, cpu = time.monotonic() - w0, time.process_time() - c0
                rec = doc.get("record") or {}
                rows[v].append({"seed": seed, "wall": wall, "cpu": cpu, "sim": doc["sim_seconds"],
                                "messages": rec.get("messages", 0), "bytes": rec.get("bytes", 0),
                                "outcome": _outcome(doc)})
                if path is not None:
                    for topic, n in _topic_bytes(path).items():
                        topics[topic] = topics.get(topic, 0) + n
                if not args.json:
                    print(f"seed {seed} {v:>6}: {wall:5.1f} s wall, {cpu:5.1f} s CPU, {doc['sim_seconds']:5.1f} sim s"
                          + (f", {rec['messages']} messages, {rec['bytes'] / 1e6:.2f} MB" if rec else ""), flush=True)
    med = statistics.median
    plain, recd = rows["none"], rows["record"]
    by_seed = {p["seed"]: p for p in plain}
    pairs = [(r, by_seed[r["seed"]]) for r in recd]
    summary = {
        "setups": args.setups,
        "median_sim_s": round(med(x["sim"] for x in plain), 1),
        "median_wall_s": {"none": round(med(x["wall"] for x in plain), 2), "record": round(med(x["wall"] for x in recd), 2)},
        "median_cpu_s": {"none": round(med(x["cpu"] for x in plain), 2), "record": round(med(x["cpu"] for x in recd), 2)},
        "extra_wall_s": round(med(r["wall"] - p["wall"] for r, p in pairs), 2),
        "extra_cpu_s": round(med(r["cpu"] - p["cpu"] for r, p in pairs), 2),
        "extra_cpu_fraction": round(med((r["cpu"] - p["cpu"]) / p["cpu"] for r, p in pairs), 3),
        "median_messages": med(x["messages"] for x in recd),
        "median_mb": round(med(x["bytes"] for x in recd) / 1e6, 2),
        "mb_per_sim_minute": round(med(60 * x["bytes"] / x["sim"] for x in recd) / 1e6, 2),
        "uncompressed_mb_by_topic": {t: round(n / 1e6, 2) for t, n in sorted(topics.items(), key=lambda kv: -kv[1])},
        "same_outcome": all(r["outcome"] == p["outcome"] for r, p in pairs),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0 if summary["same_outcome"] else 1
    s = summary
    print(f"\n{args.setups} setups of two objects (seeds {args.seed}..{args.seed + args.setups - 1}, median "
          f"{s['median_sim_s']:.0f} simulated s), interleaved; medians:")
    print(f"  without: {s['median_wall_s']['none']:.1f} s wall, {s['median_cpu_s']['none']:.1f} s CPU")
    print(f"  with --record: {s['median_wall_s']['record']:.1f} s wall, {s['median_cpu_s']['record']:.1f} s CPU; "
          f"+{s['extra_wall_s']:.2f} s wall, +{s['extra_cpu_s']:.2f} s CPU ({100 * s['extra_cpu_fraction']:.0f}%)")
    print(f"  file: {s['median_mb']:.2f} MB, {s['median_messages']:.0f} messages per setup "
          f"({s['mb_per_sim_minute']:.2f} MB per simulated minute)")
    print("  uncompressed MB by topic, all setups: "
          + ", ".join(f"{t} {mb:.2f}" for t, mb in s["uncompressed_mb_by_topic"].items()))
    print(f"  same outcome with and without: {'yes' if s['same_outcome'] else 'NO'}")
    return 0 if s["same_outcome"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
