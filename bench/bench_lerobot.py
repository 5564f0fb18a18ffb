"""Benchmark: what `--lerobot DIR` costs a setup (CPU seconds, MB), and LeRobot's own loader on it.

    .venv/bin/python bench/bench_lerobot.py [--setups 2] [--seed 0] [--robot ideal|realistic] [--keep DIR] [--json]
    python bench/bench_lerobot.py --load DIR      # LeRobotDataset reads DIR (needs the lerobot package)

The same seeded setups run without and with a LeRobot episode (world/lerobot_recorder.py, then
the append into one dataset), in an order that alternates from seed to seed (a noisy, shared
machine slows both alike).  Reported: median CPU and wall seconds per setup, the median of the
paired differences (the export's cost), the MB the dataset grows by per setup (data, videos,
meta), and whether the outcome was the same with and without.  Needs breakfast-cli[lerobot].

--load checks a dataset with LeRobot's own reader (lerobot.datasets.lerobot_dataset.LeRobotDataset):
every episode's length, one sample's keys and shapes, and that a frame decodes.  It imports
nothing of this project, so it runs in a separate environment that has lerobot; LeRobot needs
torch, which stays out of `make test`.  One way (Python 3.11; LeRobot 0.4.4 is the last release
for 3.11 and reads v3.0, and caps torch below what is on PyPI for 3.11 today, hence --no-deps):

    python3 -m venv /tmp/lr && /tmp/lr/bin/pip install torch==2.13.0      # the CPU wheel
    /tmp/lr/bin/pip install --no-deps "torchvision==0.28.*" lerobot==0.4.4
    /tmp/lr/bin/pip install "datasets>=4,<5" "huggingface-hub>=0.34.2,<0.36" "av>=15,<16" pyarrow pandas \\
        jsonlines draccus==0.10.0 einops deepdiff termcolor imageio "packaging<26" accelerate
    /tmp/lr/bin/python bench/bench_lerobot.py --load DIR

PyPI's torchvision wheel is built against CUDA torch: beside the CPU torch its C ops do not load,
and `import torchvision` fails registering them; emptying torchvision/_meta_registrations.py and
_autograd_registrations.py in that throwaway environment lets LeRobot import (it uses torchvision's
transforms, not those ops).  Neither of LeRobot 0.4's video decoders runs there (torchcodec's wheel
needs CUDA torch too, torchvision 0.28 has no VideoReader), so --load then decodes the frames LeRobot
asks for with PyAV (_pyav_frames) and says so in its output ("video_decoder").
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

BREAKFASTS = [["milk", "cup"], ["juice", "glass"], ["cereal", "bowl"], ["coffee", "mug"]]


def _outcome(doc) -> str:
    def strip(d):
        if isinstance(d, dict):
            return {k: strip(v) for k, v in d.items() if k not in ("wall_seconds", "cpu_seconds", "lerobot")}
        return [strip(v) for v in d] if isinstance(d, list) else d

    return json.dumps(strip(doc), sort_keys=True)


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file() and not p.name.startswith(".lerobot"))


def _pyav_frames(video_path, timestamps, tolerance_s, backend=None):
    """A stand-in for LeRobot 0.4's decode_video_frames where neither of its decoders can run (a CPU
    torch from PyPI: torchcodec's and torchvision's PyPI wheels need CUDA torch, and torchvision 0.28
    has no VideoReader): the frames nearest each timestamp, refused past tolerance_s as LeRobot's
    own decoders refuse them, as float CxHxW in [0, 1]."""
    import av
    import numpy as np
    import torch

    with av.open(str(video_path)) as c:
        frames = [(float(f.time), f.to_ndarray(format="rgb24")) for f in c.decode(video=0)]
    times = np.array([t for t, _ in frames])
    out = []
    for ts in timestamps:
        i = int(np.argmin(np.abs(times - ts)))
        if abs(times[i] - ts) > tolerance_s:
            raise AssertionError(f"no frame within {tolerance_s} s of {ts} s in {video_path} (nearest {times[i]})")
        out.append(torch.from_numpy(frames[i][1]).permute(2, 0, 1).float() / 255)
    return torch.stack(out)


def load_check(root: Path) -> int:
    """LeRobot's own loader on DIR; 0 when every check holds."""
    try:
        from lerobot.datasets import lerobot_dataset
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
    except ImportError as exc:
        print(f"lerobot is not installed here ({exc}); see this file's docstring for how to install it")
        return 2
    info = json.loads((root / "meta" / "info.json").read_text())
    ds = LeRobotDataset("local/breakfast", root=root)
    decoder = "lerobot's own"
    try:
        sample = ds[len(ds) // 2]
    except (AttributeError, OSError, RuntimeError) as exc:  # no video decoder LeRobot can use here
        lerobot_dataset.decode_video_frames = _pyav_frames
        decoder = f"PyAV stand-in ({type(exc).__name__}: {str(exc)[:80]})"
        sample = ds[len(ds) // 2]
    shapes = {k: tuple(v.shape) for k, v in sample.items() if hasattr(v, "shape")}
    lengths = [int(ds.meta.episodes[i]["length"]) for i in range(ds.meta.total_episodes)]
    checks = {
        "frames": len(ds) == info["total_frames"] == sum(lengths),
        "episodes": ds.meta.total_episodes == info["total_episodes"],
        "state": shapes.get("observation.state") == tuple(info["features"]["observation.state"]["shape"]),
        "action": shapes.get("action") == tuple(info["features"]["action"]["shape"]),
        "head": "observation.images.head" in shapes and shapes["observation.images.head"][0] == 3,
        "task": isinstance(sample.get("task"), str) and sample["task"].startswith("set the breakfast"),
    }
    last = ds[len(ds) - 1]  # the last frame of the last episode decodes from its video file
    checks["last_frame"] = "observation.images.head" in last
    print(json.dumps({"lerobot_frames": len(ds), "episodes": ds.meta.total_episodes, "fps": ds.fps,
                      "video_decoder": decoder,
                      "sample_shapes": {k: list(v) for k, v in shapes.items()}, "task": sample.get("task"),
                      "checks": checks}, indent=2))
    return 0 if all(checks.values()) else 1


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--setups", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--robot", default="realistic")
    ap.add_argument("--keep", type=Path, help="write the dataset here (kept) instead of a temporary directory")
    ap.add_argument("--load", type=Path, help="only check DIR with LeRobot's LeRobotDataset")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.load is not None:
        return load_check(args.load)

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.recording.lerobot_dataset import append_episodes
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import default_detector, run_setup
    from breakfast_cli.world.lerobot_recorder import EpisodeRecorder

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)
    rows = {"none": [], "lerobot": []}
    with tempfile.TemporaryDirectory(prefix="bench-lerobot-") as tmp:
        root = args.keep or Path(tmp) / "ds"
        for k in range(args.setups):
            seed = args.seed + k
            items = BREAKFASTS[k % len(BREAKFASTS)]
            for v in (["none", "lerobot"] if k % 2 == 0 else ["lerobot", "none"]):
                before = _size(root) if root.exists() else 0
                w0, c0 = time.monotonic(), time.process_time()
                ep = EpisodeRecorder(Path(tmp) / f"stage-{seed}", items, seed) if v == "lerobot" else None
                doc = setup_outcome(lambda obs: run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=detect,
                                                          robot=args.robot, observers=obs), None, {"seed": seed}, ep)
                if ep is not None:
                    append_episodes(root, [ep.stage])
                wall, cpu = time.monotonic() - w0, time.process_time() - c0
                added = (_size(root) - before) if v == "lerobot" else 0
                rows[v].append({"seed": seed, "wall": wall, "cpu": cpu, "sim": doc["sim_seconds"], "bytes": added,
                                "frames": (doc.get("lerobot") or {}).get("frames", 0), "outcome": _outcome(doc)})
                if not args.json:
                    print(f"seed {seed} {v:>7}: {wall:5.1f} s wall, {cpu:5.1f} s CPU, {doc['sim_seconds']:5.1f} sim s"
                          + (f", {rows[v][-1]['frames']} frames, +{added / 1e6:.2f} MB" if ep else ""), flush=True)
        med = statistics.median
        plain, lr = rows["none"], rows["lerobot"]
        by_seed = {p["seed"]: p for p in plain}
        pairs = [(r, by_seed[r["seed"]]) for r in lr]
        videos = {d.name: round(_size(d) / 1e6 / args.setups, 2) for d in (root / "videos").iterdir()}
        s = {
            "setups": args.setups, "robot": args.robot,
            "median_sim_s": round(med(x["sim"] for x in plain), 1),
            "median_cpu_s": {"none": round(med(x["cpu"] for x in plain), 2), "lerobot": round(med(x["cpu"] for x in lr), 2)},
            "median_wall_s": {"none": round(med(x["wall"] for x in plain), 2), "lerobot": round(med(x["wall"] for x in lr), 2)},
            "extra_cpu_s": round(med(r["cpu"] - p["cpu"] for r, p in pairs), 2),
            "extra_wall_s": round(med(r["wall"] - p["wall"] for r, p in pairs), 2),
            "median_frames": med(x["frames"] for x in lr),
            "mb_per_setup": round(med(x["bytes"] for x in lr) / 1e6, 2),
            "mb_per_setup_by_video": videos,
            "same_outcome": all(r["outcome"] == p["outcome"] for r, p in pairs),
        }
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"\n{args.setups} setups ({args.robot} robot, median {s['median_sim_s']:.0f} simulated s), interleaved; medians:")
        print(f"  without: {s['median_cpu_s']['none']:.1f} s CPU ({s['median_wall_s']['none']:.1f} s wall)")
        print(f"  with --lerobot: {s['median_cpu_s']['lerobot']:.1f} s CPU ({s['median_wall_s']['lerobot']:.1f} s wall);"
              f" +{s['extra_cpu_s']:.1f} s CPU, +{s['extra_wall_s']:.1f} s wall per setup")
        print(f"  dataset: +{s['mb_per_setup']:.2f} MB and {s['median_frames']:.0f} frames per setup "
              f"(videos: {', '.join(f'{k} {v:.2f} MB' for k, v in videos.items())})")
        print(f"  same outcome with and without: {'yes' if s['same_outcome'] else 'NO'}")
    return 0 if s["same_outcome"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
