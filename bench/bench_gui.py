"""Benchmark: the study page's speed (page ready, camera frame latency, CPU added to a setup).

    .venv/bin/python bench/bench_gui.py [--loads 15] [--setups 3] [--items apple,bread] [--json]

* page ready: `breakfast gui --no-sim` on a store taught paper-7, a headless Chromium loads
  the page ``--loads`` times; ready is the page's own mark (catalog, memory and STM shown,
  events connected) in ms since the navigation began (performance.now()), first load apart.
* frame latency: `breakfast gui --sim`, one Bring of ``--items`` from the page; for every
  head-camera frame, the page's receive time minus the wall time the robot took it (one
  machine, one clock): median, 95th percentile and max.
* CPU added: the same setup (same seed) run in-process ``--setups`` times without and with the
  page's observer and detection tap feeding a Channel that one subscriber drains as a page's
  event stream would; process CPU seconds (all threads) and wall seconds, medians.

Targets (the GUI's issue): ready < 300 ms, latency < 0.5 s, CPU added < 10 %.
Needs the gui extra, selenium and Debian's chromium + chromium-driver.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))  # the browser and server helpers the GUI tests use


def _median(xs):
    return statistics.median(xs) if xs else float("nan")


def _pct(xs, q):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))] if xs else float("nan")


def page_ready(tmp: Path, loads: int) -> dict:
    from gui_support import chromium, gui_server

    home = tmp / "ready-home"
    import subprocess

    subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "--from-file", "paper-7"],
                   check=True, capture_output=True)
    times = []
    with gui_server(home, "--no-sim") as (url, _), chromium(tmp) as d:
        for _ in range(loads + 1):
            d.get(url)
            t0 = time.monotonic()
            while d.execute_script("return document.body.dataset.ready") != "1":
                if time.monotonic() - t0 > 30:
                    raise RuntimeError("the page never became ready")
                time.sleep(0.01)
            times.append(d.execute_script("return window.breakfastReadyMs"))
    return {"first_ms": times[0], "median_ms": _median(times[1:]), "max_ms": max(times[1:]), "loads": loads}


def frame_latency(tmp: Path, items: list[str]) -> dict:
    import subprocess

    from selenium.webdriver.common.by import By

    from gui_support import chromium, gui_server

    home = tmp / "latency-home"
    subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "bench", "--items", ",".join(items)],
                   check=True, capture_output=True)
    with gui_server(home, "--sim") as (url, proc), chromium(tmp) as d:
        d.get(url)
        while d.execute_script("return document.body.dataset.ready") != "1":
            time.sleep(0.01)
        cpu0 = _proc_cpu(proc.pid)
        t0 = time.monotonic()
        d.find_element(By.ID, "name").send_keys("bench")
        d.find_element(By.ID, "bring").click()
        while "The robot is done" not in d.find_element(By.ID, "message").text:
            if "rror" in d.find_element(By.ID, "message").text or time.monotonic() - t0 > 600:
                raise RuntimeError(d.find_element(By.ID, "message").text)
            time.sleep(0.05)
        wall = time.monotonic() - t0
        cpu = _proc_cpu(proc.pid) - cpu0
        live = d.execute_script("return window.breakfastLive")
    lat = live["latencies"]
    return {"frames": len(lat), "median_s": _median(lat), "p95_s": _pct(lat, 0.95), "max_s": max(lat) if lat else None,
            "rooms": live["rooms"], "server_cpu_s": cpu, "wall_s": wall}


def _proc_cpu(pid: int) -> float:
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def cpu_added(items: list[str], setups: int, seed: int = 0) -> dict:
    from breakfast_cli.catalog import load_catalog
    from breakfast_cli.episode import default_detector, run_setup
    from breakfast_cli.gui.live import Channel, LiveView, tap_detections
    from breakfast_cli.scene import load_scene

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog)

    loop = asyncio.new_event_loop()
    channel = Channel()
    channel.bind(loop)
    received = {"events": 0, "bytes": 0}

    async def page():  # one page draining its event stream
        async for text in channel.subscribe():
            received["events"] += 1
            received["bytes"] += len(text)

    threading.Thread(target=loop.run_forever, daemon=True).start()
    asyncio.run_coroutine_threadsafe(page(), loop)

    def one(with_gui: bool):
        c0, w0 = time.process_time(), time.monotonic()
        kw = {"observers": [LiveView(channel, items)]} if with_gui else {}
        det = tap_detections(detect, channel) if with_gui else detect
        result = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=det, **kw)
        return time.process_time() - c0, time.monotonic() - w0, result.to_json()

    one(False)  # warm-up: first-use costs (textures, imports) belong to neither
    rows = {"without": [], "with": []}
    outcomes = {}
    for _ in range(setups):
        for key, flag in (("without", False), ("with", True)):
            cpu, wall, doc = one(flag)
            rows[key].append((cpu, wall))
            outcomes.setdefault(key, json.dumps(doc["objects"], sort_keys=True))
    loop.call_soon_threadsafe(loop.stop)
    base = _median([c for c, _ in rows["without"]])
    gui = _median([c for c, _ in rows["with"]])
    return {"items": items, "setups": setups, "cpu_s_without": base, "cpu_s_with": gui,
            "wall_s_without": _median([w for _, w in rows["without"]]), "wall_s_with": _median([w for _, w in rows["with"]]),
            "cpu_added_pct": 100.0 * (gui - base) / base, "events": received["events"], "event_mb": received["bytes"] / 1e6,
            "same_outcome": outcomes["without"] == outcomes["with"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=15)
    ap.add_argument("--setups", type=int, default=3)
    ap.add_argument("--items", default="milk,cup,apple")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    items = args.items.split(",")
    with tempfile.TemporaryDirectory(prefix="bench-gui-") as tmp:
        ready = page_ready(Path(tmp), args.loads)
        latency = frame_latency(Path(tmp), items)
    cpu = cpu_added(items, args.setups)
    doc = {"page_ready": ready, "frame_latency": latency, "cpu": cpu}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"page ready: median {ready['median_ms']:.0f} ms over {ready['loads']} loads (max {ready['max_ms']:.0f}, "
          f"first load {ready['first_ms']:.0f}); target < 300 ms")
    print(f"frame latency ({latency['frames']} head frames, Bring {args.items}): median {latency['median_s'] * 1000:.0f} ms, "
          f"p95 {latency['p95_s'] * 1000:.0f} ms, max {latency['max_s'] * 1000:.0f} ms; target < 500 ms "
          f"({latency['rooms']} room views; server {latency['server_cpu_s']:.2f} CPU s over {latency['wall_s']:.1f} wall s)")
    print(f"CPU added to a setup of {args.items} (median of {cpu['setups']}): {cpu['cpu_s_without']:.2f} -> "
          f"{cpu['cpu_s_with']:.2f} CPU s ({cpu['cpu_added_pct']:+.1f} %), wall {cpu['wall_s_without']:.2f} -> "
          f"{cpu['wall_s_with']:.2f} s; {cpu['events']} events, {cpu['event_mb']:.1f} MB; "
          f"same outcome: {cpu['same_outcome']}; target < 10 %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
