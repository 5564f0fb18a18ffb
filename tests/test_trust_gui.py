"""The page's guard on every address (issue 35): a Host allow-list on 127.0.0.2 as on 127.0.0.1,
cookies another app set never break a request, deep JSON is a 400, a client that leaves mid-body
leaves no traceback, and a home that is a file is refused before the server starts."""

from __future__ import annotations

import asyncio
import json
import socket
import time

import pytest

from gui_support import gui_server
from test_gui import _log, _request

pytest.importorskip("starlette")


def _asgi(guard, method="GET", path="/api/status", headers=(), body=b""):
    """One request straight into the guard (no socket): (status, body)."""
    sent, calls = [], {"n": 0}

    async def receive():
        calls["n"] += 1
        return {"type": "http.request", "body": body if calls["n"] == 1 else b"", "more_body": False}

    async def send(message):
        sent.append(message)

    async def app(scope, receive, send):
        await send({"type": "http.response.start", "status": 200, "headers": []})
        await send({"type": "http.response.body", "body": b"{}"})

    from breakfast_cli.gui.guard import Guard

    scope = {"type": "http", "method": method, "path": path, "query_string": b"",
             "headers": [(k.lower().encode("latin-1"), v.encode("latin-1")) for k, v in headers]}
    asyncio.run(Guard(app, guard["token"], guard["hosts"])(scope, receive, send))
    start = next(m for m in sent if m["type"] == "http.response.start")
    return start["status"], b"".join(m.get("body", b"") for m in sent if m["type"] == "http.response.body")


@pytest.mark.parametrize("bound", ["127.0.0.2", "127.1.2.3", "::1", "127.0.0.1", "10.1.2.3", "0.0.0.0"])
def test_a_foreign_host_is_refused_on_every_address(bound):
    """DNS rebinding: every loopback address (all of 127.0.0.0/8), and any other, answers only to
    its own address (localhost only on 127.0.0.1 and ::1, the addresses that name resolves to)."""
    from breakfast_cli.gui.guard import allowed_hosts

    port = 8765
    guard = {"token": None, "hosts": allowed_hosts(bound, port)}
    shown = f"[{bound}]" if ":" in bound else bound
    for evil in ("evil.example", f"evil.example:{port}", f"rebound.attacker.test:{port}", ""):
        assert _asgi(guard, headers=[("host", evil)])[0] == 421, evil
        assert _asgi(guard, "POST", "/api/teach", headers=[("host", evil), ("origin", f"http://{evil}"),
                                                           ("content-type", "application/json")])[0] == 421
    if bound != "0.0.0.0":
        assert _asgi(guard, headers=[("host", f"{shown}:{port}")])[0] == 200
        assert _asgi(guard, headers=[("host", f"{shown}:{port + 1}")])[0] == 421
    localhost = _asgi(guard, headers=[("host", f"localhost:{port}")])[0]
    assert localhost == (200 if bound in ("127.0.0.1", "::1") else 421)
    if bound == "0.0.0.0":  # every address of the machine, as a literal; never a name
        assert _asgi(guard, headers=[("host", f"192.168.1.20:{port}")])[0] == 200
        assert _asgi(guard, headers=[("host", f"[fe80::1]:{port}")])[0] == 200
        assert _asgi(guard, headers=[("host", "192.168.1.20:1")])[0] == 421


@pytest.mark.parametrize("name", ["a/b", "a,b", "(x)", "<y>", "@z", "q?", "a b", 'x"y', "ü", "=", ";;"])
def test_an_odd_cookie_from_another_app_breaks_nothing(name):
    """Cookies are shared across ports: a name with a character http.cookies refuses was a 500."""
    from breakfast_cli.gui.guard import COOKIE, allowed_hosts

    token = "t0k3n-for-the-study-0123456789"
    guard = {"token": token, "hosts": allowed_hosts("127.0.0.1", 80)}
    host = [("host", "127.0.0.1:80")]
    assert _asgi(guard, headers=host + [("cookie", f"{name}=1")])[0] == 401
    assert _asgi(guard, headers=host + [("cookie", f"{name}=1; {COOKIE}={token}")])[0] == 200
    assert _asgi(guard, headers=host + [("cookie", f'{COOKIE}="{token}"; {name}=2')])[0] == 200


def test_the_body_reader_refuses_deep_json_in_one_line():
    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.gui.guard import MAX_BODY, parse_body

    deep = b"[" * 8000 + b"]" * 8000
    assert len(deep) < MAX_BODY
    for body in (deep, b'{"a":' * 3000 + b"1" + b"}" * 3000, b"\xff\xfe", b"NaN", b"[1]"):
        with pytest.raises(BreakfastError) as exc:
            parse_body(body)
        assert "\n" not in str(exc.value)
    assert parse_body(b' {"name": "x"} ') == {"name": "x"} and parse_body(b"") == {}


def _raw(port: int, data: bytes, read: bool = True) -> bytes:
    with socket.create_connection(("127.0.0.1", port), timeout=20) as s:
        s.sendall(data)
        if not read:
            return b""
        out = b""
        while True:
            chunk = s.recv(65536)
            if not chunk:
                return out
            out += chunk


def test_gui_over_http_deep_json_disconnects_and_a_foreign_host(run, home):
    """On a real server: deep JSON is a 400 (not a 500 and a RecursionError), a client that hangs
    up mid-body leaves no traceback, a foreign Host is a 421, and the server still answers."""
    run("teach", "--from-file", "paper-7")
    with gui_server(home, "--json") as (url, proc):
        port = proc.started["port"]
        origin = f"http://127.0.0.1:{port}"
        deep = json.dumps({"name": "x"})[:-1] + ', "items": ' + "[" * 5000 + "]" * 5000 + "}"
        status, body, _ = _request(url + "api/teach", "POST", None, {"Content-Type": "application/json",
                                                                     "Origin": origin})
        assert status == 400  # no name
        req = (f"POST /api/teach HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nOrigin: {origin}\r\n"
               f"Content-Type: application/json\r\nContent-Length: {len(deep)}\r\nConnection: close\r\n\r\n{deep}")
        answer = _raw(port, req.encode())
        assert answer.startswith(b"HTTP/1.1 400") and b"nested deeper" in answer
        for _ in range(3):  # a body promised and never sent in full
            _raw(port, (f"POST /api/teach HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nOrigin: {origin}\r\n"
                        "Content-Type: application/json\r\nContent-Length: 5000\r\n\r\n{\"name\": ").encode(),
                 read=False)
        rebound = _raw(port, f"GET /api/memory HTTP/1.1\r\nHost: evil.example:{port}\r\nConnection: close\r\n\r\n"
                       .encode())
        assert rebound.startswith(b"HTTP/1.1 421") and b"paper" not in rebound and b"milk" not in rebound
        time.sleep(1.0)
        assert _request(url + "api/status")[0] == 200
        err = "".join(proc.stderr_lines)
    assert "Traceback" not in err and "ClientDisconnect" not in err and "RecursionError" not in err, err
    assert all(e["outcome"]["status"] != 500 for e in _log(home))


@pytest.mark.parametrize("make", ["file", "fifo", "devnull"])
def test_gui_refuses_a_home_that_is_not_a_directory(run, tmp_path, make):
    import os

    home = tmp_path / "home-file"
    if make == "file":
        home.write_text("not a store")
    elif make == "fifo":
        os.mkfifo(home)
    else:
        home = "/dev/null"
    err = run("--home", home, "gui", "--port", "0", code=2).stderr
    assert f"home {home} exists and is not a directory" in err
