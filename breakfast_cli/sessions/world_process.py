"""The world in a driver process of its own, seen from the mind's side.

    with WorldProcess() as wp:                         # starts python -m breakfast_cli.world.process
        told = wp.setup(scene=..., catalog=..., seed=0, robot="realistic", robot_seed=0,
                        info={...}, captures=None, video=None, record=None)
        port = wp.port                                 # a FetchPort: the mind's only door
        ...                                            # the mind runs on it
        result = wp.score(report)                      # breakfast_cli.port.outcome.SetupResult
    wp.round_trips, wp.world_cpu_seconds

The household, the robot's Hardware, the truth log, the scorer, the room camera and any
recording live in the child process; this process holds a socket and what comes back over it,
plain data only, so it never imports breakfast_cli.world (tests/test_mind_apart.py checks).
The child is stopped by its pid when the block ends, whatever happened in it.
"""

from __future__ import annotations

import dataclasses
import os
import socket
import subprocess
import sys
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


class WorldProcess:
    def __init__(self):
        self._proc = None
        self._conn = None
        self.port: FetchPort | None = None
        self._end: PipeEnd | None = None

    def __enter__(self) -> WorldProcess:
        from multiprocessing.connection import Connection

        ours, theirs = socket.socketpair()
        env = {**os.environ, **_CHILD_ENV}
        try:
            self._proc = subprocess.Popen([sys.executable, "-m", "breakfast_cli.world.process", str(theirs.fileno())],
                                          pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL,
                                          stdout=subprocess.DEVNULL, env=env)
        finally:
            theirs.close()
        self._conn = Connection(ours.detach())
        return self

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
        watchers = [w for w in watchers if hasattr(w, "on_publish")]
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
        """The mind's report, scored against the world's truth there (plain data back)."""
        return self._request("score", plain(report))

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
        finally:
            if self._proc is not None:
                try:
                    self._proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self._proc.kill()
                    self._proc.wait()


class _WatchedPort(FetchPort):
    """A FetchPort that also hands what the mind publishes to watchers in the mind's process
    (a terminal's step line): what the mind says is the mind's to show."""

    __slots__ = ("_watchers",)

    def __init__(self, channel_end, watchers):
        self._watchers = tuple(watchers)
        super().__init__(channel_end)

    def publish(self, topic: str, data) -> None:
        super().publish(topic, data)
        for w in self._watchers:
            w.on_publish(self.sim_time, topic, data)
