"""The world in a driver process of its own, seen from the mind's side.

    with WorldProcess(events=None) as wp:              # starts python -m breakfast_cli.world.process
                                                       # (events(kind, data): what a page's room feed sends)
        told = wp.setup(scene=..., catalog=..., seed=0, robot="realistic", robot_seed=0,
                        info={...}, captures=None, video=None, record=None)
        port = wp.port                                 # a FetchPort: the mind's only door
        ...                                            # the mind runs on it
        result = wp.score(report)                      # breakfast_cli.port.outcome.SetupResult
        wp.score_objects(reports, believed); wp.head_view(seed, "qvga")   # a Gymnasium env's reward, picture
        wp.judge_camera(moments)                       # a calibration judged at the robot's stamps
    wp.round_trips, wp.port_cpu_seconds

The household, the robot's Hardware, the truth log, the scorer, the room camera and any
recording live in the child process; this process holds a socket and what comes back over it,
plain data only, so it never imports breakfast_cli.world (tests/test_mind_apart.py checks).
The child is stopped by its pid when the block ends, whatever happened in it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import socket
import subprocess
import sys
import threading
import types

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.port.channel import ChannelClosed, RemoteError
from breakfast_cli.port.fetch import FetchPort
from breakfast_cli.port.pipe import PipeEnd

# The physics runs on one thread; a threaded BLAS in the driver would only compete with the
# mind's process for the same cores (orchestration/blas.py says the same of workers).
_CHILD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def plain(value):
    """A copy of the mind's report made of builtins, numpy arrays and SimpleNamespaces, so the
    world side reads its fields without importing the mind's classes."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return types.SimpleNamespace(**{k: plain(v) for k, v in vars(value).items()})
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(plain(v) for v in value)
    return value


def _raise(kind: str, message: str):
    if kind == "BreakfastError":
        raise BreakfastError(message)
    raise RuntimeError(f"the world's driver failed: {kind}: {message}")


EVENTS_WAIT_S = 10.0  # after the score: how long the room feed's last events may take to arrive


class WorldProcess:
    def __init__(self, events=None):
        self._proc = None
        self._conn = None
        self.port: FetchPort | None = None
        self._end: PipeEnd | None = None
        self._on_event = events
        self._events = None
        self._reader = None
        self._drained = threading.Event()

    def __enter__(self) -> WorldProcess:
        from multiprocessing.connection import Connection

        ours, theirs = socket.socketpair()
        pairs = [theirs]
        if self._on_event is not None:  # a second, one-way socket: the world's events for a page
            ev_ours, ev_theirs = socket.socketpair()
            pairs.append(ev_theirs)
        env = {**os.environ, **_CHILD_ENV}
        try:
            self._proc = subprocess.Popen([sys.executable, "-m", "breakfast_cli.world.process",
                                           *(str(s.fileno()) for s in pairs)],
                                          pass_fds=tuple(s.fileno() for s in pairs), stdin=subprocess.DEVNULL,
                                          stdout=subprocess.DEVNULL, env=env)
        finally:
            for s in pairs:
                s.close()
        self._conn = Connection(ours.detach())
        if self._on_event is not None:
            self._events = Connection(ev_ours.detach())
            self._reader = threading.Thread(target=self._read_events, name="world-events", daemon=True)
            self._reader.start()
        return self

    def _read_events(self) -> None:
        """Hand each event the world sends to the caller's callback, until the world goes; the
        "table" event is the feed's last."""
        try:
            while True:
                kind, data = self._events.recv()
                self._on_event(kind, data)
                if kind == "table":
                    self._drained.set()
        except (EOFError, OSError):
            pass
        finally:
            self._drained.set()

    def _request(self, kind: str, body=None):
        try:
            self._conn.send((kind, body))
            status, value = self._conn.recv()
        except (EOFError, OSError) as e:
            raise ChannelClosed(f"the world's driver process went away ({type(e).__name__}; exit code "
                                f"{self._proc.poll()})") from None
        if status != "ok":
            _raise(*value)
        return value

    def setup(self, watchers=(), **spec) -> tuple:
        """Build the household and the robot there; (the start pose the robot is told, the site:
        spec's "site", or without one the household's as its owner made it).  ``watchers`` (in
        this process) are handed what the mind publishes on the port."""
        from breakfast_cli.house.site import parse_site

        hello = self._request("setup", spec)
        site = spec.get("site")
        if site is None and "site_files" in hello:
            site = parse_site(hello["site_files"], "survey")
        self._end = PipeEnd(self._conn)
        watchers = [w for w in watchers if hasattr(w, "on_publish") or hasattr(w, "on_frame")]
        try:
            self.port = _WatchedPort(self._end, watchers) if watchers else FetchPort(self._end)
        except RemoteError as e:
            _raise(e.kind, str(e))
        return hello["told_start"], site

    @property
    def port_cpu_seconds(self) -> float:
        """This side's CPU seconds sending batches and unpacking replies."""
        return self._end.cpu_seconds if self._end is not None else 0.0

    @property
    def round_trips(self) -> int:
        return self._end.round_trips if self._end is not None else 0

    def score(self, report):
        """The mind's report, scored against the world's truth there (plain data back).  With a
        room feed, its last events (the final room view, the table) have been handed on when
        this returns."""
        result = self._request("score", plain(report))
        if self._reader is not None:
            self._drained.wait(EVENTS_WAIT_S)
        return result

    def score_objects(self, reports, believed: dict) -> list[dict]:
        """Each report's object as the scorer sees it now (ObjectOutcome JSON each)."""
        return self._request("score_objects", (plain(list(reports)), dict(believed)))

    def head_view(self, seed, mode: str):
        """The head camera rendered now on a noise stream of its own (a body.camera Frame)."""
        return self._request("head_view", {"seed": list(seed), "mode": mode})

    def judge_camera(self, moments) -> dict:
        """The world's judgement of the camera the robot believes in at its stamps
        (world/calibration_judge.py): {"before", "after"}."""
        return self._request("judge_camera", [tuple(m) for m in moments])

    def close_record(self, outcome: dict) -> dict:
        """Close the world side's recording with this outcome: {"record": facts} or {"error": why}."""
        return self._request("record", outcome)

    def discard(self) -> None:
        try:
            self._request("discard")
        except (ChannelClosed, RuntimeError, BreakfastError):
            pass

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is not None and self._conn is not None:
                self.discard()
            if self._conn is not None:
                try:
                    self._request("close")
                except (ChannelClosed, RuntimeError, BreakfastError):
                    pass
                self._conn.close()
            if self._events is not None:
                self._reader.join(5)
                self._events.close()
        finally:
            if self._proc is not None:
                try:
                    self._proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self._proc.kill()
                    self._proc.wait()


class _WatchedPort(FetchPort):
    """A FetchPort that also hands what the mind publishes, and the frames its camera gives it,
    to watchers in the mind's process (a terminal's step line, a page's live view): what the
    mind says and sees is the mind's to show."""

    __slots__ = ("_watchers",)

    def __init__(self, channel_end, watchers):
        self._watchers = tuple(watchers)
        super().__init__(channel_end)

    def publish(self, topic: str, data) -> None:
        super().publish(topic, data)
        for w in self._watchers:
            if hasattr(w, "on_publish"):
                w.on_publish(self.sim_time, topic, data)

    def camera_frame(self, mode: str = "vga"):
        frame = super().camera_frame(mode)
        for w in self._watchers:
            if hasattr(w, "on_frame"):
                w.on_frame(self.sim_time, frame)
        return frame


@contextlib.contextmanager
def robot_apart(robot: str = "realistic", seed: int = 0, robot_seed: int = 0, scene=None, scene_path=None,
                catalog=None, start=None, camera_correction: dict | None = None, site=None, **world):
    """(the world's driver, the site, the robot's mind: a Robot on the port) for a task that
    is not a setup (Table I's teaching look, a calibration).  The world is built in its own
    process from ``scene`` (or the file ``scene_path``, loaded there: this process then never
    holds it), the body at ``start`` (a pose, {"at": table}, or the dock); the mind starts from
    ``site`` (default: the household's, as its owner made it) and the start pose it is told.
    ``world``: more of the driver's spec ("place_on_dining", "keep_awake")."""
    from breakfast_cli.robot.estimator import make_localiser
    from breakfast_cli.robot.robot import Robot

    with WorldProcess() as wp:
        told, site = wp.setup(scene=scene, scene_path=None if scene_path is None else str(scene_path),
                              catalog=catalog, seed=seed, robot=robot, robot_seed=robot_seed, start=start,
                              captures=None, video=None, record=None, info={}, site=site, **world)
        house = site.mind_scene()
        try:
            mind = Robot(wp.port, house, make_localiser(robot, house, told, seed, grid=site.occupancy()),
                         camera_correction if robot == "realistic" else None)
        except BaseException:
            wp.port.close()
            raise
        try:
            yield wp, site, mind
        finally:
            try:
                mind.close()
            finally:
                wp.port.close()
