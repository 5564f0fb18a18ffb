"""Who may ask the page's server what: checked on every request, before any route runs.

* Host, on every address: only a Host header naming the bound address with its port is served
  (plus ``localhost`` on 127.0.0.1 and ::1, the two addresses that name resolves to), so a web
  page elsewhere cannot reach the server through DNS rebinding, on 127.0.0.2 as on 127.0.0.1.
  Bound to every address (0.0.0.0, ::), the host must be an IP address literal with the port:
  a rebinding attack needs a DNS name, and no name is served.
* Token (always when bound beyond loopback, or when --token is given): every request must
  carry it, as ``?token=`` on the URL `breakfast gui` printed (the page then keeps it in a
  SameSite=Strict cookie), or in the ``X-Breakfast-Token`` header.
* Changes (any method but GET and HEAD) must come from the page itself: an ``Origin`` equal
  to the server's own, a JSON body, and with a token set, the token in the header (a cookie
  alone is not enough).
* Bodies: at most MAX_BODY bytes: a larger Content-Length is refused here, and the server
  counts a body as it arrives (server.read_inputs), so a chunked one is no way around it;
  :func:`parse_body` reads it (JSON within limits: deep nesting is a 400, not a RecursionError).
* Cookies are read leniently (:func:`cookie_value`): another app on the same host may set any
  cookie (cookies are shared across ports), and none may break a request.
"""

from __future__ import annotations

import hmac
import ipaddress
import json
from urllib.parse import parse_qs

from breakfast_cli.base.errors import BreakfastError

MAX_BODY = 16 * 1024  # the largest JSON an action takes (a name and a catalog's items) is well under this
COOKIE = "breakfast_token"
HEADER = "x-breakfast-token"
LOOPBACK = ("127.0.0.1", "localhost", "[::1]")  # the names of 127.0.0.1 and ::1 (each may be reached as the other)
MAX_DEPTH = 16  # an action's JSON is two levels deep
SAFE = ("GET", "HEAD")
HEADERS = [  # every response: no framing, no sniffing, nothing from elsewhere, no referrer
    (b"content-security-policy", b"default-src 'self'; img-src 'self' data:; script-src 'self'; style-src 'self'; "
                                 b"connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'"),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
    (b"x-frame-options", b"DENY"),
]


class AllowedHosts:
    """The Host headers a server bound to ``host``:``port`` answers to (``header in hosts``)."""

    def __init__(self, host: str, port: int):
        addr = ipaddress.ip_address(host)
        self.port = port
        self.any_literal = addr.is_unspecified  # 0.0.0.0 or ::: any address of this machine, as a literal
        shown = f"[{addr}]" if addr.version == 6 else str(addr)
        names = set(LOOPBACK) if str(addr) in ("127.0.0.1", "::1") else {shown}
        self.names = {f"{n}:{port}" for n in names} | ({*names} if port == 80 else set())
        self.example = f"{'127.0.0.1' if addr.is_unspecified else shown}:{port}"

    def __contains__(self, header: str) -> bool:
        header = header.strip().lower()
        if header in self.names:
            return True
        if not self.any_literal:
            return False
        name, _, port = header.rpartition(":")
        if port != str(self.port) or not name:
            return False
        try:
            ipaddress.ip_address(name[1:-1] if name.startswith("[") and name.endswith("]") else name)
        except ValueError:
            return False  # a DNS name: what a rebinding attack needs
        return True


def allowed_hosts(host: str, port: int) -> AllowedHosts:
    """The Host allow-list of every server, whatever address it is bound to."""
    return AllowedHosts("127.0.0.1" if host == "localhost" else host, port)


def cookie_value(header: str, name: str) -> str | None:
    """One cookie's value from a Cookie header, whatever else the header holds (http.cookies
    raises on a name with '/', ',', '(' ... that another app on this host may have set)."""
    for part in header.split(";"):
        key, sep, value = part.strip().partition("=")
        if sep and key.strip() == name:
            value = value.strip()
            return value[1:-1] if len(value) >= 2 and value[0] == value[-1] == '"' else value
    return None


def parse_body(body: bytes) -> dict:
    """An action's request body: empty, or one JSON object within MAX_BODY and MAX_DEPTH."""
    from breakfast_cli.base.yamlio import Limits, parse_json

    if not body.strip():
        return {}
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise BreakfastError("the request body is not JSON (not UTF-8)") from None
    doc = parse_json(text, "the request body", Limits(max_bytes=MAX_BODY, max_depth=MAX_DEPTH))
    if not isinstance(doc, dict):
        raise BreakfastError("the request body must be a JSON object")
    return doc


class Guard:
    def __init__(self, app, token: str | None, hosts, max_body: int = MAX_BODY):
        if hosts is None:
            raise ValueError("a Host allow-list is required on every address (allowed_hosts)")
        self.app = app
        self.token = token
        self.hosts = hosts
        self.max_body = max_body

    async def __call__(self, scope, receive, send):
        if scope["type"] == "lifespan":
            return await self.app(scope, receive, send)
        if scope["type"] != "http":
            return
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        method = scope["method"]
        host = headers.get("host", "")
        if host not in self.hosts:
            return await refuse(send, 421, f"this server answers to {self.hosts.example} only")
        query_token = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token", [None])[0]
        header_token = headers.get(HEADER)
        set_cookie = False
        if self.token is not None:
            cookie_token = cookie_value(headers.get("cookie", ""), COOKIE)
            given = header_token if method not in SAFE else (header_token or query_token or cookie_token)
            if given is None or not hmac.compare_digest(given.encode(), self.token.encode()):
                why = ("this request needs the token" if method in SAFE else
                       "a change needs the token in the X-Breakfast-Token header")
                return await refuse(send, 401, f"{why}: open the URL `breakfast gui` printed")
            set_cookie = query_token is not None and query_token == self.token and cookie_token != self.token
        if method not in SAFE:
            origin = headers.get("origin")
            if origin != f"http://{host}":
                return await refuse(send, 403, "cross-origin request refused: changes come from the page itself")
            if headers.get("content-type", "").split(";")[0].strip() != "application/json":
                return await refuse(send, 415, "a change must be sent as application/json")
        try:
            length = int(headers.get("content-length", "0") or 0)
        except ValueError:
            return await refuse(send, 400, "bad Content-Length")
        if length > self.max_body:
            return await refuse(send, 413, f"request body over {self.max_body} bytes")

        async def secured_send(message):
            if message["type"] == "http.response.start":
                extra = list(HEADERS)
                if set_cookie:
                    extra.append((b"set-cookie", f"{COOKIE}={self.token}; HttpOnly; SameSite=Strict; Path=/".encode()))
                message = {**message, "headers": list(message.get("headers", [])) + extra}
            await send(message)

        await self.app(scope, receive, secured_send)


async def refuse(send, status: int, message: str) -> None:
    body = json.dumps({"error": message}).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                            *HEADERS]})
    await send({"type": "http.response.body", "body": body})
