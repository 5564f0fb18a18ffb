"""Benchmark: the study page's speed (page ready, camera frame latency, CPU added to a setup).

    .venv/bin/python bench/bench_gui.py [--loads 15] [--setups 3] [--items apple,bread] [--tabs 2] [--json]

Every figure is taken with ``--tabs`` pages open on the server (a participant's and a
researcher's, by default): the others stay connected to the event stream throughout.

* page ready: `breakfast gui --no-sim` on a store taught paper-7, a headless Chromium loads
  the page ``--loads`` times; ready is the page's own mark (catalog, memory and STM shown,
  events connected) in ms since the navigation began (performance.now()), first load apart.
* frame latency: `breakfast gui --sim`, one Bring of ``--items`` from the page; for every
  head-camera frame, the page's receive time minus the wall time the robot's hardware
  handed the rendered frame to its observers (one machine, one clock): median, 95th
  percentile and max.
* CPU added: the same setup (same seed) run in-process ``--setups`` times without and with the
  page's observer and detection tap feeding a Channel that one subscriber drains as a page's
  event stream would.  The GUI's own CPU (thread CPU time inside the observer's and the tap's
  calls, plus the event loop's thread) over the setup's CPU seconds is the figure; whole-setup
  CPU and wall seconds with and without, medians, are printed beside it (on a loaded machine
  their difference is mostly noise).

Targets: ready < 300 ms, latency < 0.5 s, CPU added < 10 %.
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


def _open_tabs(d, url: str, n: int) -> list[str]:
    """n - 1 more tabs on the page, connected; the first tab is current again after."""
    first = d.current_window_handle
    others = []
    for _ in range(n - 1):
        d.switch_to.new_window("tab")
        d.get(url)
        while d.execute_script("return document.body.dataset.ready") != "1":
            time.sleep(0.01)
        others.append(d.current_window_handle)
    d.switch_to.window(first)
    return others


def page_ready(tmp: Path, loads: int, tabs: int = 2) -> dict:
    from gui_support import chromium, gui_server

    home = tmp / "ready-home"
    import subprocess

    subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "teach", "--from-file", "paper-7"],
                   check=True, capture_output=True)
    times = []
    with gui_server(home, "--no-sim") as (url, _), chromium(tmp) as d:
        d.get(url)
        _open_tabs(d, url, tabs)
        for _ in range(loads + 1):
            d.get(url)
            t0 = time.monotonic()
            while d.execute_script("return document.body.dataset.ready") != "1":
                if time.monotonic() - t0 > 30:
                    raise RuntimeError("the page never became ready")
                time.sleep(0.01)
            times.append(d.execute_script("return window.breakfastReadyMs"))
    return {"first_ms": times[0], "median_ms": _median(times[1:]), "max_ms": max(times[1:]), "loads": loads, "tabs": tabs}


def frame_latency(tmp: Path, items: list[str], tabs: int = 2) -> dict:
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
        others = _open_tabs(d, url, tabs)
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
        lat = list(live["latencies"])
        per_tab = [len(lat)]
        for h in others:  # every tab's frames count: the second one is the researcher's
            d.switch_to.window(h)
            more = d.execute_script("return window.breakfastLive.latencies")
            per_tab.append(len(more))
            lat += more
    return {"frames": len(lat), "frames_per_tab": per_tab, "median_s": _median(lat), "p95_s": _pct(lat, 0.95),
            "max_s": max(lat) if lat else None, "rooms": live["rooms"], "server_cpu_s": cpu, "wall_s": wall, "tabs": tabs}


def _proc_cpu(pid: int) -> float:
    import os

    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def cpu_added(items: list[str], setups: int, seed: int = 0, tabs: int = 2) -> dict:
    from breakfast_cli.gui.live import Channel, LiveView, tap_detections
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.sessions.episode import default_detector, run_setup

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
    readers = [asyncio.run_coroutine_threadsafe(page(), loop) for _ in range(tabs)]  # every tab drains its own stream
    own = {"cpu": 0.0}  # CPU seconds spent in the page's observer and tap themselves (their threads)

    class TimedView(LiveView):
        def _timed(self, fn, *args):
            c0 = time.thread_time()
            try:
                return fn(*args)
            finally:
                own["cpu"] += time.thread_time() - c0

        def on_world_event(self, kind, data):
            return self._timed(super().on_world_event, kind, data)

        def on_frame(self, t, frame):
            return self._timed(super().on_frame, t, frame)

        def on_publish(self, t, topic, data):
            return self._timed(super().on_publish, t, topic, data)

        def finish(self):
            return self._timed(super().finish)

    def timed_tap(detect):
        tapped = tap_detections(lambda *a: detect_box["dets"], channel)

        def run(rgb, depth, intr, pose):
            detect_box["dets"] = detect(rgb, depth, intr, pose)  # the robot's own detection: not the GUI's cost
            c0 = time.thread_time()
            try:
                return tapped(rgb, depth, intr, pose)
            finally:
                own["cpu"] += time.thread_time() - c0

        return run

    detect_box = {}

    async def loop_cpu():
        return time.thread_time()

    def one(with_gui: bool):
        c0, w0 = time.process_time(), time.monotonic()
        kw = {"observers": [TimedView(channel, items)]} if with_gui else {}
        det = timed_tap(detect) if with_gui else detect
        result = run_setup(items, seed=seed, catalog=catalog, scene=scene, detect=det, **kw)
        # this process (the mind's, the page's) and the world's driver (its room feed renders there)
        return (time.process_time() - c0 + (result.world_cpu_seconds or 0.0), time.monotonic() - w0,
                result.to_json())

    one(False)  # warm-up: first-use costs (textures, imports) belong to neither
    loop0 = asyncio.run_coroutine_threadsafe(loop_cpu(), loop).result()
    rows = {"without": [], "with": []}
    outcomes = {}
    for _ in range(setups):
        for key, flag in (("without", False), ("with", True)):
            cpu, wall, doc = one(flag)
            rows[key].append((cpu, wall))
            outcomes.setdefault(key, json.dumps(doc["objects"], sort_keys=True))
    time.sleep(0.2)  # the last events drained
    loop_s = asyncio.run_coroutine_threadsafe(loop_cpu(), loop).result() - loop0
    for reader in readers:
        reader.cancel()
    time.sleep(0.05)
    loop.call_soon_threadsafe(loop.stop)
    base = _median([c for c, _ in rows["without"]])
    gui = _median([c for c, _ in rows["with"]])
    own_s = (own["cpu"] + loop_s) / setups
    return {"items": items, "setups": setups, "cpu_s_without": base, "cpu_s_with": gui,
            "wall_s_without": _median([w for _, w in rows["without"]]), "wall_s_with": _median([w for _, w in rows["with"]]),
            "cpu_added_pct": 100.0 * (gui - base) / base, "gui_own_cpu_s": own_s, "gui_own_pct": 100.0 * own_s / base,
            "tabs": tabs, "events_per_setup": received["events"] / setups, "events": received["events"], "event_mb": received["bytes"] / 1e6,
            "same_outcome": outcomes["without"] == outcomes["with"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--loads", type=int, default=15)
    ap.add_argument("--setups", type=int, default=3)
    ap.add_argument("--items", default="milk,cup,apple")
    ap.add_argument("--tabs", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    items = args.items.split(",")
    with tempfile.TemporaryDirectory(prefix="bench-gui-") as tmp:
        ready = page_ready(Path(tmp), args.loads, args.tabs)
        latency = frame_latency(Path(tmp), items, args.tabs)
    cpu = cpu_added(items, args.setups, tabs=args.tabs)
    doc = {"page_ready": ready, "frame_latency": latency, "cpu": cpu}
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(f"{args.tabs} tabs open throughout")
    print(f"page ready: median {ready['median_ms']:.0f} ms over {ready['loads']} loads (max {ready['max_ms']:.0f}, "
          f"first load {ready['first_ms']:.0f}); target < 300 ms")
    print(f"frame latency ({latency['frames']} head frames over the tabs {latency['frames_per_tab']}, Bring {args.items}): median {latency['median_s'] * 1000:.0f} ms, "
          f"p95 {latency['p95_s'] * 1000:.0f} ms, max {latency['max_s'] * 1000:.0f} ms; target < 500 ms "
          f"({latency['rooms']} room views; server {latency['server_cpu_s']:.2f} CPU s over {latency['wall_s']:.1f} wall s)")
    print(f"CPU added to a setup of {args.items}: the page's observer, tap and event loop spent "
          f"{cpu['gui_own_cpu_s']:.3f} CPU s a setup, {cpu['gui_own_pct']:.1f} % of the setup's {cpu['cpu_s_without']:.2f} "
          f"CPU s; target < 10 %")
    print(f"  whole setups, median of {cpu['setups']}: {cpu['cpu_s_without']:.2f} -> {cpu['cpu_s_with']:.2f} CPU s "
          f"({cpu['cpu_added_pct']:+.1f} %), wall {cpu['wall_s_without']:.2f} -> {cpu['wall_s_with']:.2f} s; "
          f"{cpu['events_per_setup']:.0f} events a setup; same outcome: {cpu['same_outcome']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
