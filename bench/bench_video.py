"""Benchmark: what `--video` costs a setup (wall and CPU seconds, frames, file size).

    .venv/bin/python bench/bench_video.py [--setups 6] [--seed 0] [--formats gif,mp4] [--json]

The same seeded setups run without a video and with each format, side by side: for every
seed the variants run one after the other, in an order that rotates from seed to seed, so a
noisy, shared machine slows all of them alike.  Reported per variant: the median wall and
CPU seconds per setup, the median of the paired differences against the plain run of the
same seed (the video's cost), frames per setup, file size, and whether the outcome (the JSON
without wall times and the video's own facts) was the same as without the video.  CPU counts
this process and, for MP4, the ffmpeg child (getrusage of waited-for children).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

BREAKFASTS = [["milk", "cup"], ["juice", "glass"], ["cereal", "bowl"], ["coffee", "mug"]]


def _cpu() -> float:
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + kids.ru_utime + kids.ru_stime


def _outcome(doc: dict) -> str:
    doc = {k: v for k, v in doc.items() if k not in ("wall_seconds", "video")}
    return json.dumps(doc, sort_keys=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--formats", default="gif,mp4", help="comma-separated: gif, mp4 (mp4 needs breakfast-cli[video])")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

    formats = [f.strip() for f in args.formats.split(",") if f.strip()]
    variants = ["none"] + formats
    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    rows = {v: [] for v in variants}
    with tempfile.TemporaryDirectory(prefix="bench-video-") as tmp:
        for k in range(args.setups):
            seed = args.seed + k
            items = BREAKFASTS[k % len(BREAKFASTS)]
            order = variants[k % len(variants):] + variants[:k % len(variants)]  # rotate who goes first
            for v in order:
                video = None if v == "none" else Path(tmp) / f"seed-{seed}.{v}"
                w0, c0 = time.monotonic(), _cpu()
                r = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect, video=video)
                wall, cpu = time.monotonic() - w0, _cpu() - c0
                doc = r.to_json()
                rows[v].append({"seed": seed, "wall": wall, "cpu": cpu, "sim": doc["sim_seconds"],
                                "frames": (doc.get("video") or {}).get("frames", 0),
                                "bytes": (doc.get("video") or {}).get("bytes", 0), "outcome": _outcome(doc)})
                if not args.json:
                    print(f"seed {seed} {v:>4}: {wall:5.1f} s wall, {cpu:5.1f} s CPU, {doc['sim_seconds']:5.1f} sim s"
                          + (f", {rows[v][-1]['frames']} frames, {rows[v][-1]['bytes'] / 1e6:.2f} MB" if video else ""),
                          flush=True)
    med = statistics.median
    plain = rows["none"]
    summary = {}
    for v in variants:
        r = rows[v]
        s = {"setups": len(r), "median_wall_s": round(med(x["wall"] for x in r), 2),
             "median_cpu_s": round(med(x["cpu"] for x in r), 2), "median_sim_s": round(med(x["sim"] for x in r), 1)}
        if v != "none":
            s.update({
                "extra_wall_s": round(med(x["wall"] - p["wall"] for x, p in zip(r, plain)), 2),
                "extra_cpu_s": round(med(x["cpu"] - p["cpu"] for x, p in zip(r, plain)), 2),
                "extra_cpu_fraction": round(med((x["cpu"] - p["cpu"]) / p["cpu"] for x, p in zip(r, plain)), 3),
                "median_frames": med(x["frames"] for x in r),
                "median_mb": round(med(x["bytes"] for x in r) / 1e6, 2),
                "kb_per_frame": round(med(x["bytes"] / max(1, x["frames"]) for x in r) / 1e3, 1),
                "ms_cpu_per_frame": round(med(1000 * (x["cpu"] - p["cpu"]) / max(1, x["frames"])
                                              for x, p in zip(r, plain)), 1),
                "same_outcome": all(x["outcome"] == p["outcome"] for x, p in zip(r, plain)),
            })
        summary[v] = s
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"\n{args.setups} setups of two objects (seeds {args.seed}..{args.seed + args.setups - 1}), interleaved; medians:")
    print(f"{'video':>6} {'wall s':>7} {'CPU s':>6} {'+wall s':>8} {'+CPU s':>7} {'+CPU':>6} {'frames':>7} "
          f"{'MB':>6} {'kB/frame':>9} {'CPU ms/frame':>13} same outcome")
    for v, s in summary.items():
        if v == "none":
            print(f"{v:>6} {s['median_wall_s']:7.1f} {s['median_cpu_s']:6.1f}   (sim {s['median_sim_s']:.0f} s per setup)")
            continue
        print(f"{v:>6} {s['median_wall_s']:7.1f} {s['median_cpu_s']:6.1f} {s['extra_wall_s']:8.2f} {s['extra_cpu_s']:7.2f} "
              f"{100 * s['extra_cpu_fraction']:5.0f}% {s['median_frames']:7.0f} {s['median_mb']:6.2f} "
              f"{s['kb_per_frame']:9.1f} {s['ms_cpu_per_frame']:13.1f} {'yes' if s['same_outcome'] else 'NO'}")
    return 0 if all(s.get("same_outcome", True) for s in summary.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
