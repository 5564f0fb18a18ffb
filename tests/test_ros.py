"""The mind over ROS 1, on a real ROS graph: a rosmaster on 127.0.0.1, the simulated Fetch
(`breakfast ros-driver`) and `serve --ros` as real processes, stopped by pid.

Without Debian's ROS 1 these tests skip and say why; under CI=true a missing package fails them.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client
from pathlib import Path

import pytest

from breakfast_cli.ros_msgs import ros_missing
from conftest import INTERRUPTIBLE

ROOT = Path(__file__).resolve().parent.parent
RATE = "2"  # the simulated Fetch at twice real time: a two-object setup in about a minute


def _need_ros():
    import shutil

    why = ros_missing() or (None if shutil.which("rosmaster") else "rosmaster is not installed (Debian's ros-core)")
    if why is not None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI=true and {why}: `make install` installs Debian's ROS 1 as root")
        pytest.skip(f"{why}: apt-get install the Debian packages in breakfast_cli/ros_msgs/build.py, then make install")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(proc, sig=signal.SIGTERM, timeout=20.0):
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


class Graph:
    """A rosmaster of the test's own, and the processes started on it."""

    def __init__(self, tmp: Path):
        port = _free_port()
        self.uri = f"http://127.0.0.1:{port}"
        self.env = {**os.environ, "ROS_MASTER_URI": self.uri, "ROS_IP": "127.0.0.1", "ROS_HOME": str(tmp / "ros"),
                    "BREAKFAST_HOME": str(tmp / "home"), "PYTHONUNBUFFERED": "1"}
        self.env.pop("ROS_HOSTNAME", None)
        self.tmp = tmp
        self.procs = []
        self.master = self.start(["rosmaster", "--core", "-p", str(port)], "master")
        self.wait(lambda: self._call("getSystemState") is not None, 15, "the rosmaster")

    def start(self, argv, name, stdin=subprocess.DEVNULL, serves=True):
        out = open(self.tmp / f"{name}.out", "w")
        err = open(self.tmp / f"{name}.err", "w")
        p = subprocess.Popen(argv, env=self.env, stdout=out, stderr=err, stdin=stdin, cwd=self.tmp,
                             **INTERRUPTIBLE)  # these tests stop their processes with Ctrl-C
        p.name, p.serves = name, serves  # serves: runs until stopped (a wait fails when it dies)
        self.procs.append(p)
        return p

    def breakfast(self, *args, name="serve", serves=False):
        return self.start([sys.executable, "-m", "breakfast_cli", *map(str, args)], name, serves=serves)

    def run(self, *args, timeout=240.0, name="serve"):
        p = self.breakfast(*args, name=name)
        p.wait(timeout)
        return p.returncode, self.read(name, "out"), self.read(name, "err")

    def read(self, name, stream):
        return (self.tmp / f"{name}.{stream}").read_text()

    def _call(self, method, *args):
        try:
            code, _, value = getattr(xmlrpc.client.ServerProxy(self.uri), method)("/test", *args)
        except OSError:
            return None
        return value if code == 1 else None

    def topic_types(self) -> dict:
        return dict(self._call("getTopicTypes") or [])

    def publishers(self) -> dict:
        state = self._call("getSystemState") or [[], [], []]
        return {topic: nodes for topic, nodes in state[0]}

    def wait(self, cond, timeout, what):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if cond():
                return
            for p in self.procs:
                if p.serves and p.poll() is not None:
                    raise AssertionError(f"{p.name} exited {p.returncode}: {self.read(p.name, 'err')[-2000:]}")
            time.sleep(0.1)
        raise AssertionError(f"{what} did not come up in {timeout:.0f} s")

    def driver(self, *args):
        p = self.breakfast("ros-driver", "--json", "--rate", RATE, *args, name="driver", serves=True)
        self.wait(lambda: "/gripper_controller/gripper_action/status" in self.publishers(), 60, "the simulated Fetch")
        return p

    def stop_driver(self, p) -> dict:
        _stop(p, signal.SIGINT, timeout=30)
        assert p.returncode == 0, self.read("driver", "err")
        return json.loads(self.read("driver", "out"))

    def close(self):
        for p in reversed(self.procs):
            _stop(p)


@pytest.fixture
def graph(tmp_path):
    _need_ros()
    g = Graph(tmp_path)
    try:
        yield g
    finally:
        g.close()
    assert all(p.poll() is not None for p in g.procs)


def _teach(graph):
    rc, _, err = graph.run("teach", "--from-file", "paper-7", name="teach")
    assert rc == 0, err


def _store(graph) -> dict:
    home = graph.tmp / "home"
    return {p.name: p.read_bytes() for p in sorted(home.iterdir()) if p.is_file() and not p.name.endswith(".lock")}


def _one_error_line(err: str) -> str:
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, err
    return lines[0]


def test_control_msgs_are_the_upstream_messages():
    """Generated here from the documented fields, they must hash as control_msgs does (a real
    Fetch's controllers would refuse any other)."""
    _need_ros()
    from control_msgs.msg import FollowJointTrajectoryAction, GripperCommandAction

    assert FollowJointTrajectoryAction._md5sum == "bc4f9b743838566551c0390c65f1a248"
    assert GripperCommandAction._md5sum == "950b2a6ebe831f5d4f4ceaba3d8be01e"


@pytest.mark.slow  # a ROS graph with the simulated Fetch
def test_two_object_breakfast_over_ros_scored_by_the_driver(graph):
    import shutil

    _teach(graph)
    # the owner's own site (here the shipped one, as if saved from gmapping): what the mind starts with
    owner = graph.tmp / "owner-site"
    shutil.copytree(Path(__file__).resolve().parents[1] / "sim_scenes" / "sites" / "tidy", owner)
    (owner / "map.yaml").write_text((owner / "map.yaml").read_text().replace("source: floor plan", "source: gmapping"))
    driver = graph.driver("--household", "tidy")
    rc, out, err = graph.run("serve", "milk-in-a-cup", "--ros", "--yes", "--json", "--seed", "0", "--site", owner)
    assert rc == 0, err
    mind = json.loads(out)
    truth = graph.stop_driver(driver)
    assert mind["robot"]["site"]["map_source"] == "gmapping" and mind["robot"]["site"]["source"] == str(owner)
    assert mind["robot"]["over"] == "ros" and mind["scored_by"] == "robot"
    assert truth["scored"] and truth["robot"]["household"] == "tidy"
    assert [o["item"] for o in mind["objects"]] == [o["item"] for o in truth["objects"]] == ["milk", "cup"]
    assert mind["correct"] and truth["correct"]
    for believed, scored in zip(mind["objects"], truth["objects"]):
        assert believed["delivered"] == scored["delivered"], (believed, scored)
    # the day is in STM as the robot believed it went
    rc, out, _ = graph.run("stm", "show", "--json", name="stm")
    days = json.loads(out)["window"]
    assert days[-1]["breakfast"] == "milk-in-a-cup" and days[-1]["correct"] is True
    # it drove and moved its arm through the Fetch's interfaces
    assert truth["received"]["cmd_vel"] > 0
    assert truth["received"]["goals"]["/arm_controller/follow_joint_trajectory"] > 0
    assert truth["received"]["goals"]["/gripper_controller/gripper_action"] > 0


@pytest.mark.slow  # a ROS graph with the simulated Fetch
def test_interfaces_and_a_dry_run_that_sends_nothing(graph):
    from breakfast_cli.ros_msgs import fetch as F

    _teach(graph)
    driver = graph.driver()
    types = graph.topic_types()
    for topic, kind in F.TOPICS.items():
        if topic not in (F.CMD_VEL,):  # /cmd_vel is the driver's subscription; a publisher names its type
            assert types.get(topic) == kind, (topic, types.get(topic))
    for ns, kind in F.ACTIONS.items():
        base = kind.removesuffix("Action")
        assert types.get(f"{ns}/status") == "actionlib_msgs/GoalStatusArray"
        assert types.get(f"{ns}/result") == f"{base}ActionResult"
        assert types.get(f"{ns}/feedback") == f"{base}ActionFeedback"
    pubs = graph.publishers()
    for topic in (F.JOINT_STATES, F.ODOM, F.SCAN, F.CLOCK):
        assert pubs[topic] == ["/fetch_sim"]
    before = _store(graph)
    site = Path(__file__).resolve().parents[1] / "sim_scenes" / "sites" / "tidy"  # an owner's map and marks
    rc, out, err = graph.run("serve", "milk-in-a-cup", "--ros", "--dry-run", "--json", "--site", str(site))
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["dry_run"] and doc["first_drive"], doc
    assert "sensors:" in err and "laser 661 beams" in err
    truth = graph.stop_driver(driver)
    assert truth["received"]["cmd_vel"] == 0
    assert all(n == 0 for n in truth["received"]["goals"].values()), truth["received"]
    assert _store(graph) == before  # no day logged


def _twists(graph) -> list[list[str]]:
    """`rostopic echo -p /cmd_vel`'s rows: time, linear x y z, angular x y z."""
    return [r.split(",") for r in graph.read("cmd_vel", "out").splitlines() if r and not r.startswith("%")]


def _moving(row) -> bool:
    return float(row[1]) != 0.0 or float(row[6]) != 0.0


def _driving(graph):
    """A taught store, the driver, a /cmd_vel listener, and `serve --ros` a second into its first drive:
    (the store as it was, driver, listener, serve)."""
    _teach(graph)
    before = _store(graph)
    driver = graph.driver()
    listener = graph.start(["rostopic", "echo", "-p", "/cmd_vel"], "cmd_vel")
    serve = graph.breakfast("serve", "milk-in-a-cup", "--ros", "--yes", "--json")
    graph.wait(lambda: any(_moving(r) for r in _twists(graph)), 90, "the mind's first twist")
    time.sleep(1.0)  # driving
    return before, driver, listener, serve


@pytest.mark.slow  # a ROS graph with the simulated Fetch
def test_driver_killed_mid_run_stops_the_mind_in_one_line(graph):
    before, driver, listener, serve = _driving(graph)
    driver.kill()
    driver.wait(10)
    serve.wait(30)
    err = graph.read("serve", "err")
    assert serve.returncode == 1, err
    line = _one_error_line(err)
    assert "the robot was stopped" in line and "/joint_states" in line, line
    assert graph.read("serve", "out") == ""
    time.sleep(0.5)
    _stop(listener, signal.SIGINT)
    rows = _twists(graph)
    assert any(_moving(r) for r in rows)  # it was driving
    assert not _moving(rows[-1]), rows[-1]  # and its last word was: stop
    assert _store(graph) == before


@pytest.mark.slow  # a ROS graph with the simulated Fetch
def test_stale_joint_states_stop_the_base_within_the_bound(graph):
    from breakfast_cli.port.ros_port import RESUME_WITHIN, STALE_AFTER, WATCHDOG_PERIOD

    fake = graph.start([sys.executable, str(ROOT / "tests" / "ros_fake_fetch.py")], "fake")
    graph.wait(lambda: "ready" in graph.read("fake", "out"), 30, "the stand-in Fetch")
    probe = graph.start([sys.executable, "-c", (
        "from breakfast_cli.port.ros_port import RosFetchPort, RobotStopped\n"
        "port = RosFetchPort()\n"
        "port.command_base(0.3, 0.0)\n"
        "try:\n"
        "    while True:\n"
        "        port.step(1)\n"
        "except RobotStopped as e:\n"
        "    print('stopped:', e, flush=True)\n"
        "finally:\n"
        "    port.close()\n")], "probe")
    graph.wait(lambda: "twist" in graph.read("fake", "out"), 30, "the probe's twist")
    time.sleep(0.5)
    fake.send_signal(signal.SIGUSR1)
    probe.wait(STALE_AFTER + RESUME_WITHIN + 10)
    assert probe.returncode == 0, graph.read("probe", "err")
    assert "/joint_states" in graph.read("probe", "out")
    events = [line.split() for line in graph.read("fake", "out").splitlines()]
    stopped_at = next(float(e[1]) for e in events if e[0] == "joint_states-stopped")
    twists = [(float(e[1]), float(e[2]), float(e[3])) for e in events if e[0] == "twist"]
    assert any(v != 0.0 for _, v, _ in twists if _ < stopped_at)
    after = [tw for tw in twists if tw[0] > stopped_at]
    first_zero = next(t for t, v, w in after if v == 0.0 and w == 0.0)
    # the stated bound, plus a quarter second for the messages to cross a busy machine
    assert first_zero - stopped_at <= STALE_AFTER + WATCHDOG_PERIOD + 0.25, first_zero - stopped_at
    assert all(v == 0.0 and w == 0.0 for t, v, w in after if t >= first_zero)  # and it stayed stopped


def test_ros_without_ros_is_one_line_naming_the_debian_packages(run, monkeypatch):
    """On a machine without ROS 1 (simulated here: the import check says so), --ros is refused
    before any work, in one line that says what to install."""
    import breakfast_cli.ros_msgs as ros_msgs

    monkeypatch.setattr(ros_msgs, "ros_missing", lambda: "ROS 1 is not installed (rospy is missing)")
    run("teach", "--from-file", "paper-7")
    result = run("serve", "milk-in-a-cup", "--ros", "--yes", code=2)
    assert "apt-get install ros-core python3-rospy" in result.stderr and "rospy is missing" in result.stderr
    result = run("ros-driver", code=2)
    assert "apt-get install ros-core" in result.stderr


@pytest.mark.parametrize("args, says", [
    (["serve", "milk-in-a-cup", "--dry-run"], "--dry-run needs --ros"),
    (["serve", "milk-in-a-cup", "--yes"], "--yes needs --ros"),
    (["serve", "milk-in-a-cup", "--ros", "--sim"], "exclude each other"),
    (["serve", "milk-in-a-cup", "--ros", "--robot", "ideal"], "--robot ideal"),
    (["serve", "milk-in-a-cup", "--ros", "--video", "x.gif"], "--video needs --sim"),
    (["surprise", "--ros", "--count", "2", "--yes"], "one surprise at a time"),
    (["ros-driver", "--rate", "0"], "--rate must be"),
    (["ros-driver", "--scene", "nowhere.yaml"], "no such file"),
    (["serve", "milk-in-a-cup", "--sim", "--site", "x"], "--site needs --ros"),
    (["serve", "milk-in-a-cup", "--ros", "--yes", "--site", "nowhere"], "no such site directory"),
])
def test_ros_options_are_checked_first(run, args, says):
    run("teach", "--from-file", "paper-7")
    result = run(*args, code=2)
    assert says in result.stderr
    assert not (Path(os.environ["BREAKFAST_HOME"]) / "stm.json").exists()


@pytest.mark.slow  # a ROS graph with the simulated Fetch
def test_ctrl_c_stops_the_base_and_logs_nothing(graph):
    before, driver, listener, serve = _driving(graph)
    serve.send_signal(signal.SIGINT)
    serve.wait(30)
    assert serve.returncode == 130, graph.read("serve", "err")
    assert "Traceback" not in graph.read("serve", "err")
    time.sleep(0.5)
    _stop(listener, signal.SIGINT)
    assert not _moving(_twists(graph)[-1])
    truth = graph.stop_driver(driver)
    assert not truth["scored"]  # no report: the mind stopped before it had one
    assert _store(graph) == before
