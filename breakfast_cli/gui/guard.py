"""Who may ask the page's server what: checked on every request, before any route runs.

* Host: on a loopback address only Host headers naming it (127.0.0.1, localhost, ::1, with
  the port) are served, so a web page elsewhere cannot reach the server through DNS rebinding.
* Token (always when bound beyond loopback, or when --token is given): every request must
  carry it, as ``?token=`` on the URL `breakfast gui` printed (the page then keeps it in a
  SameSite=Strict cookie), or in the ``X-Breakfast-Token`` header.
* Changes (any method but GET and HEAD) must come from the page itself: an ``Origin`` equal
  to the server's own, a JSON body, and with a token set, the token in the header (a cookie
  alone is not enough).
* Bodies: at most MAX_BODY bytes: a larger Content-Length is refused here, and the server
  counts a body as it arrives (server.read_inputs), so a chunked one is no way around it.
"""

from __future__ import annotations

import hmac
import json
from http.cookies import SimpleCookie
from urllib.parse import parse_qs

MAX_BODY = 16 * 1024  # the largest JSON an action takes (a name and a catalog's items) is well under this
COOKIE = "breakfast_token"
HEADER = "x-breakfast-token"
LOOPBACK = ("127.0.0.1", "localhost", "[::1]")
SAFE = ("GET", "HEAD")
HEADERS = [  # every response: no framing, no sniffing, nothing from elsewhere, no referrer
    (b"content-security-policy", b"default-src 'self'; img-src 'self' data:; script-src 'self'; style-src 'self'; "
                                 b"connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'"),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
    (b"x-frame-options", b"DENY"),
]


def allowed_hosts(host: str, port: int) -> set[str] | None:
    """Host headers to serve (None: any, for a token-protected non-loopback address)."""
    if host in ("127.0.0.1", "localhost", "::1"):
        return {f"{h}:{port}" for h in LOOPBACK}
    return None


class Guard:
    def __init__(self, app, token: str | None, hosts: set[str] | None, max_body: int = MAX_BODY):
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
        if self.hosts is not None and host not in self.hosts:
            return await refuse(send, 421, f"this server answers to {sorted(self.hosts)[0]} only")
        query_token = parse_qs(scope.get("query_string", b"").decode("latin-1")).get("token", [None])[0]
        header_token = headers.get(HEADER)
        set_cookie = False
        if self.token is not None:
            cookie = SimpleCookie(headers.get("cookie", ""))
            cookie_token = cookie[COOKIE].value if COOKIE in cookie else None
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
