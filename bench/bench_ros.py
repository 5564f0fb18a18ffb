"""One setup over ROS 1 beside the same setup in-process; the simulated Fetch's message rates.

    .venv/bin/python bench/bench_ros.py [--items milk-in-a-cup] [--seed 0] [--rate 1] [--repeats 1]

Over ROS: a rosmaster on 127.0.0.1 (a free port), `breakfast ros-driver --rate R` (the
simulated household and Fetch, paced to R x real time) and `breakfast serve NAME --ros --yes`,
three processes; the outcome is the driver's score against its world.  In-process: `breakfast
serve NAME --sim`.  Each row: the outcome, simulated seconds, wall seconds, and CPU seconds
of each process (from wait4: every thread, rospy's included).  Medians over --repeats.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from pathlib import Path


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_cpu(p) -> float:
    """Wait for a child; its CPU seconds (user + system, all threads)."""
    _, status, ru = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)
    return ru.ru_utime + ru.ru_stime


def breakfast(env, *args, out=subprocess.PIPE):
    return subprocess.Popen([sys.executable, "-m", "breakfast_cli", *map(str, args)], env=env, stdout=out,
                            stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL)


def publishers(uri) -> dict:
    try:
        code, _, state = xmlrpc.client.ServerProxy(uri).getSystemState("/bench")
    except OSError:
        return {}
    return {t: n for t, n in state[0]} if code == 1 else {}


def over_ros(env, name, seed, rate) -> dict:
    driver_out = Path(env["BENCH_TMP"]) / "driver.json"
    with open(driver_out, "w") as f:
        driver = breakfast(env, "ros-driver", "--json", "--rate", rate, "--seed", seed, out=f)
        deadline = time.monotonic() + 60
        while "/gripper_controller/gripper_action/status" not in publishers(env["ROS_MASTER_URI"]):
            if time.monotonic() > deadline or driver.poll() is not None:
                raise SystemExit("the simulated Fetch did not come up")
            time.sleep(0.2)
        w0 = time.monotonic()
        mind = breakfast(env, "serve", name, "--ros", "--yes", "--json", "--seed", seed)
        doc = json.loads(mind.stdout.read())
        mind_cpu = wait_cpu(mind)
        wall = time.monotonic() - w0
        driver.send_signal(signal.SIGINT)
        driver_cpu = wait_cpu(driver)
    truth = json.loads(driver_out.read_text())
    return {"correct": truth["correct"], "believed": doc["correct"], "sim_seconds": doc["sim_seconds"],
            "wall_seconds": wall, "cpu_mind": mind_cpu, "cpu_driver": driver_cpu,
            "rates_sim_hz": truth["rates_sim_hz"], "rtf": truth["real_time_factor"]}


def in_process(env, name, seed) -> dict:
    w0 = time.monotonic()
    p = breakfast(env, "serve", name, "--sim", "--json", "--seed", seed)
    doc = json.loads(p.stdout.read())
    cpu = wait_cpu(p)
    return {"correct": doc["correct"], "sim_seconds": doc["sim_seconds"], "wall_seconds": time.monotonic() - w0,
            "cpu": cpu}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--items", default="milk-in-a-cup")
    ap.add_argument("--seed", default="0")
    ap.add_argument("--rate", default="1")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    from breakfast_cli.ros_msgs import ros_missing

    if ros_missing():  # `make bench` runs on: a machine without ROS skips this one
        print(f"bench_ros: skipped, {ros_missing()}")
        return
    with tempfile.TemporaryDirectory(prefix="bench-ros-") as tmp:
        port = free_port()
        env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
               "ROS_HOME": f"{tmp}/ros", "BREAKFAST_HOME": f"{tmp}/home", "BENCH_TMP": tmp}
        master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)
        try:
            subprocess.run([sys.executable, "-m", "breakfast_cli", "teach", "--from-file", "paper-7"], env=env,
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            ros, local = [], []
            for _ in range(args.repeats):
                ros.append(over_ros(env, args.items, args.seed, args.rate))
                local.append(in_process(env, args.items, args.seed))
        finally:
            master.send_signal(signal.SIGTERM)
            master.wait(20)
    med = lambda rows, k: statistics.median(r[k] for r in rows)  # noqa: E731
    print(f"{args.items}, seed {args.seed}, {args.repeats} repeat(s), medians; over ROS the driver at --rate {args.rate}")
    print(f"{'':12} {'outcome':>16} {'sim s':>7} {'wall s':>7} {'CPU s':>22}")
    print(f"{'over ROS':12} {'/'.join('correct' if r['correct'] else 'incorrect' for r in ros):>16} "
          f"{med(ros, 'sim_seconds'):7.1f} {med(ros, 'wall_seconds'):7.1f} "
          f"{med(ros, 'cpu_mind'):6.1f} mind + {med(ros, 'cpu_driver'):5.1f} driver")
    print(f"{'in-process':12} {'/'.join('correct' if r['correct'] else 'incorrect' for r in local):>16} "
          f"{med(local, 'sim_seconds'):7.1f} {med(local, 'wall_seconds'):7.1f} {med(local, 'cpu'):6.1f} (one process)")
    print(f"the robot believed: {'/'.join('correct' if r['believed'] else 'incorrect' for r in ros)}; "
          f"real-time factor {med(ros, 'rtf'):.2f}")
    print("messages per simulated second (the driver's last run):")
    for topic, hz in ros[-1]["rates_sim_hz"].items():
        print(f"  {topic:44} {hz:7.1f}")


if __name__ == "__main__":
    main()
