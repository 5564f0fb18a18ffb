"""--scheduler: the address parsed and checked before anything starts, and the scheduler heard
before Dask is handed the connection.

    parse_scheduler("tcp://10.0.0.5:8786")  -> "tcp://10.0.0.5:8786"   ("10.0.0.5:8786" too; no port: 8786)
    probe_scheduler("tcp://10.0.0.5:8786")  # connects, reads the scheduler's greeting, closes

Only tcp:// is accepted: tls:// needs certificates this command has no options for, ucx:// an
extra transport, and inproc:// names a scheduler inside this very process, which a command
never has.  The host is an IPv4 address, a bracketed IPv6 address or a DNS name (at most 253
characters, labels of at most 63); the port a number from 1 to 65535; nothing may follow it.

Bounds (why: Dask's own connect() waits for the handshake without a timeout, so a peer that
accepts and never answers hung the command, and one that sends garbage had its first eight
bytes taken as the length of a frame to allocate):

* TCP connect: CONNECT_TIMEOUT_S (5 s);
* the scheduler's greeting (a Dask scheduler writes its handshake as soon as it accepts):
  its first byte within GREETING_TIMEOUT_S (5 s) and all of it within another 5 s; its
  announced length must be at most MAX_GREETING_BYTES (1 MiB, a real one is ~200 bytes) and
  its frame table consistent, else the peer "does not speak Dask's protocol".
"""

from __future__ import annotations

import ipaddress
import re
import socket
import struct
import time

from breakfast_cli.base.errors import BreakfastError

DEFAULT_PORT = 8786
CONNECT_TIMEOUT_S = 5.0
GREETING_TIMEOUT_S = 5.0
MAX_GREETING_BYTES = 2**20
_LABEL = re.compile(r"(?!-)[A-Za-z0-9-]{1,63}(?<!-)")
_OTHER_SCHEMES = {
    "tls": "tls:// needs client certificates this command has no options for; use tcp://",
    "ucx": "ucx:// needs the UCX transport, which breakfast-cli does not install; use tcp://",
    "inproc": "inproc:// names a scheduler inside this process, which a command never has; use 'local'",
    "ws": "ws:// is not supported; use tcp://",
    "wss": "wss:// is not supported; use tcp://",
}


def _bad(text: str, why: str) -> BreakfastError:
    shown = text if len(text) <= 60 else text[:57] + "..."
    return BreakfastError(f"--scheduler must be 'local' or tcp://HOST:PORT: {why} (got {shown!r})")


def _check_host(host: str, text: str) -> str:
    if not host:
        return _fail(text, "no host in the address")
    if host.startswith("["):
        if not host.endswith("]"):
            _fail(text, "an IPv6 address must be closed by ']'")
        try:
            ipaddress.IPv6Address(host[1:-1])
        except ValueError:
            _fail(text, f"{host} is not an IPv6 address")
        return host
    if re.fullmatch(r"[0-9.]+", host):
        try:
            ipaddress.IPv4Address(host)
        except ValueError:
            _fail(text, f"{host} is not an IPv4 address")
        return host
    if len(host) > 253 or not all(_LABEL.fullmatch(label) for label in host.rstrip(".").split(".")):
        _fail(text, "the host is not an IP address or a DNS name (labels of letters, digits and '-', "
                    "at most 63 characters each, 253 in all)")
    return host


def _fail(text: str, why: str):
    raise _bad(text, why)


def parse_scheduler(text: str) -> str:
    """'local', or the canonical tcp://HOST:PORT of a --scheduler value; one line for anything else."""
    if not isinstance(text, str):
        _fail(str(text), "not an address")
    address = text.strip()
    if address == "local":
        return address
    if not address.isprintable() or any(c.isspace() for c in address):
        _fail(text, "spaces or control characters in the address")
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address  # HOST:PORT, as `dask scheduler` prints it without the scheme
        if ":" not in rest:
            _fail(text, "not an address")
    scheme = scheme.lower()
    if scheme in _OTHER_SCHEMES:
        _fail(text, _OTHER_SCHEMES[scheme])
    if scheme != "tcp":
        _fail(text, f"unknown scheme '{scheme[:20]}://'")
    if any(c in rest for c in "/?#@"):
        _fail(text, "nothing may follow the port (no path, query or user)")
    if rest.startswith("["):
        close = rest.find("]")
        if close < 0:
            _fail(text, "an IPv6 address must be closed by ']'")
        host, tail = rest[:close + 1], rest[close + 1:]
        if tail and not tail.startswith(":"):
            _fail(text, "only ':PORT' may follow an IPv6 address")
        port_text = tail[1:] if tail else None
    else:
        host, colon, port_text = rest.rpartition(":") if ":" in rest else (rest, "", None)
        if ":" in host:
            _fail(text, "an IPv6 address goes in brackets: tcp://[::1]:8786")
    _check_host(host, text)
    if port_text is None:
        port = DEFAULT_PORT
    elif not re.fullmatch(r"[0-9]{1,5}", port_text) or not 1 <= int(port_text) <= 65535:
        _fail(text, f"the port must be a number from 1 to 65535 (got '{port_text[:20]}')")
    else:
        port = int(port_text)
    return f"tcp://{host}:{port}"


def host_port(address: str) -> tuple[str, int]:
    rest = address.split("://", 1)[1]
    host, _, port = rest.rpartition(":")
    return host.strip("[]"), int(port)


def _recv_exactly(sock: socket.socket, n: int, deadline: float, address: str, what: str) -> bytes:
    chunks, got = [], 0
    while got < n:
        left = deadline - time.monotonic()
        if left <= 0:
            raise BreakfastError(f"the Dask scheduler at {address} accepted the connection but sent no {what} "
                                 f"within {GREETING_TIMEOUT_S:g} s: is it a Dask scheduler?")
        sock.settimeout(left)
        try:
            chunk = sock.recv(min(n - got, 65536))
        except socket.timeout:
            continue
        except OSError as exc:
            raise BreakfastError(f"the Dask scheduler at {address} dropped the connection ({exc.strerror or exc})") from None
        if not chunk:
            raise BreakfastError(f"the peer at {address} closed the connection before its greeting: "
                                 "it does not speak Dask's protocol")
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def probe_scheduler(address: str) -> None:
    """Connect and read a Dask scheduler's greeting within the bounds above; one line otherwise."""
    host, port = host_port(address)
    try:
        sock = socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S)
    except socket.gaierror as exc:
        raise BreakfastError(f"cannot reach the Dask scheduler at {address}: unknown host ({exc.strerror})") from None
    except (OSError, TimeoutError) as exc:
        raise BreakfastError(f"cannot reach the Dask scheduler at {address} within {CONNECT_TIMEOUT_S:g} s "
                             f"({exc.strerror or type(exc).__name__}): is `dask scheduler` running there?") from None
    with sock:
        head = _recv_exactly(sock, 8, time.monotonic() + GREETING_TIMEOUT_S, address, "greeting")
        (length,) = struct.unpack("<Q", head)
        garbage = BreakfastError(f"the peer at {address} does not speak Dask's protocol (its greeting "
                                 f"announces {length} bytes): is that port a Dask scheduler's?")
        if not 16 <= length <= MAX_GREETING_BYTES:
            raise garbage
        body = _recv_exactly(sock, length, time.monotonic() + GREETING_TIMEOUT_S, address, "complete greeting")
        (frames,) = struct.unpack_from("<Q", body)
        if not 1 <= frames <= 64 or len(body) < 8 * (frames + 1):
            raise garbage
        sizes = struct.unpack_from(f"<{frames}Q", body, 8)
        if sum(sizes) > MAX_GREETING_BYTES:
            raise garbage
