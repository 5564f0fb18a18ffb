"""--scheduler is parsed before anything starts, and a peer that is not a Dask scheduler gets one
line within the stated bounds: one that accepts and never answers, one that sends garbage (each a
local socket on 127.0.0.1, a free port, closed by the test)."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from conftest import snapshot

HOST = "127.0.0.1"


@pytest.mark.parametrize("address, why", [
    ("tcp://127.0.0.1:notaport", "the port must be a number"),
    ("tcp://127.0.0.1:", "the port must be a number"),
    ("tcp://127.0.0.1:0", "the port must be a number"),
    ("tcp://127.0.0.1:65536", "the port must be a number"),
    ("tcp://[::1", "closed by ']'"),
    ("tcp://[::zz]:8786", "not an IPv6 address"),
    ("tcp://::1:8786", "goes in brackets"),
    ("tcp://127.0.0.1:8786/path", "nothing may follow the port"),
    ("tcp://127.0.0.1:8786?x=1", "nothing may follow the port"),
    ("tcp://user@127.0.0.1:8786", "nothing may follow the port"),
    ("inproc://x", "inside this process"),
    ("ucx://127.0.0.1:8786", "UCX"),
    ("tls://127.0.0.1:8786", "certificates"),
    ("http://127.0.0.1:8786", "unknown scheme"),
    ("tcp://" + "a" * 300 + ":8786", "not an IP address or a DNS name"),
    ("tcp://999.1.1.1:8786", "not an IPv4 address"),
    ("tcp://-bad-.example:8786", "not an IP address or a DNS name"),
    ("tcp://:8786", "no host"),
    ("not an address", "--scheduler must be"),
    ("tcp://127.0.0.1:87\n86", "control characters"),
])
def test_a_bad_scheduler_address_is_one_line_before_anything_starts(run, taught, tmp_path, address, why):
    before = snapshot(taught)
    err = run("simulate-days", "--sim", "--days", "1", "--scheduler", address, code=2).stderr
    assert why in err and err.startswith("error: --scheduler must be")
    assert snapshot(taught) == before


@pytest.mark.parametrize("address, canonical", [
    ("tcp://127.0.0.1:8786", "tcp://127.0.0.1:8786"),
    ("127.0.0.1:9000", "tcp://127.0.0.1:9000"),
    ("tcp://[::1]:8786", "tcp://[::1]:8786"),
    ("tcp://sched.example.org", "tcp://sched.example.org:8786"),
    (" local ", "local"),
])
def test_good_addresses_are_canonical(address, canonical):
    from breakfast_cli.orchestration.scheduler_address import parse_scheduler

    assert parse_scheduler(address) == canonical


class Peer:
    """A TCP listener on 127.0.0.1 (a free port) that accepts and then does ``behave(conn)``."""

    def __init__(self, behave):
        self.sock = socket.socket()
        self.sock.bind((HOST, 0))
        self.sock.listen(4)
        self.port = self.sock.getsockname()[1]
        self.conns = []
        self.behave = behave
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            self.behave(conn)

    def close(self):
        for c in self.conns:
            c.close()
        self.sock.close()
        self.thread.join(5)


@pytest.fixture
def peer():
    made = []

    def make(behave):
        made.append(Peer(behave))
        return made[-1]

    yield make
    for p in made:
        p.close()


def _merge_free_command(port, out):
    return ["reproduce", "all", "--seeds", "0..0", "--days", "1", "--scheduler", f"tcp://{HOST}:{port}", "--out", out]


def test_a_silent_peer_is_one_line_within_the_greeting_bound(run, peer, tmp_path):
    from breakfast_cli.orchestration.scheduler_address import CONNECT_TIMEOUT_S, GREETING_TIMEOUT_S

    p = peer(lambda conn: None)  # accepts, says nothing, never closes
    out = tmp_path / "report"
    t0 = time.monotonic()
    err = run(*_merge_free_command(p.port, out), code=2).stderr
    assert time.monotonic() - t0 < CONNECT_TIMEOUT_S + GREETING_TIMEOUT_S + 3
    assert "accepted the connection but sent no greeting" in err and not out.exists()


@pytest.mark.parametrize("garbage", [b"\xff" * 8 + b"junk", b"HTTP/1.1 200 OK\r\n\r\n", b"\x10" + bytes(7) + bytes(16)])
def test_a_peer_that_sends_garbage_is_one_line_not_an_allocation(run, peer, tmp_path, garbage):
    p = peer(lambda conn: conn.sendall(garbage))
    out = tmp_path / "report"
    t0 = time.monotonic()
    err = run(*_merge_free_command(p.port, out), code=2).stderr
    assert time.monotonic() - t0 < 15
    assert ("does not speak Dask's protocol" in err or "sent no complete greeting" in err) and not out.exists()


def test_a_peer_that_hangs_up_is_one_line(run, peer, tmp_path):
    p = peer(lambda conn: conn.close())
    err = run(*_merge_free_command(p.port, tmp_path / "r"), code=2).stderr
    assert "closed the connection before its greeting" in err


def test_bounded_gives_up_on_a_call_that_never_returns():
    import threading as th

    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.orchestration.dask_engine import bounded

    never = th.Event()
    t0 = time.monotonic()
    with pytest.raises(BreakfastError, match="no answer within 0.3 s"):
        bounded(never.wait, 0.3, "waiting")
    assert time.monotonic() - t0 < 2
    never.set()
    assert bounded(lambda: 7, 1, "x") == 7
