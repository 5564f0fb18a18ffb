"""A synchronous message channel between the robot's mind and a hardware server thread.

    client, serve = open_channel()         # serve(handler) runs in the server's thread
    reply = client.call(batch)              # batch: [(op, args), ...]; the last one's reply

The mind's end holds two locks and a one-slot mailbox, nothing else: the handler (and
whatever world objects it holds) lives only in the server thread's frame, so nothing
reachable from the mind's objects leads to it.  Calls are strictly alternating, as a robot
driver's request/response, so the outcome is the same as a direct call: same seed, same run.

A round trip costs about 8 microseconds of CPU here (two lock hand-offs; a pipe to another
process costs about 24); motor commands ride with the next request (FetchPort), so a setup
makes about one round trip per physics stretch.
"""

from __future__ import annotations

import _thread
import threading


class ChannelClosed(RuntimeError):
    pass


class RemoteError(Exception):
    """An error the hardware raised, by kind and message (its traceback stays on its side)."""

    def __init__(self, kind: str, message: str):
        super().__init__(message)
        self.kind = kind


class ChannelEnd:
    """The mind's end of the channel."""

    __slots__ = ("_request", "_reply", "_box", "_closed", "_pending")

    def __init__(self, request, reply, box):
        self._request = request
        self._reply = reply
        self._box = box
        self._closed = False
        self._pending = False  # a request is out (an interrupt came while waiting for its reply)

    def call(self, batch):
        if self._closed:
            raise ChannelClosed("the robot's hardware is switched off")
        self._box[0] = batch
        self._pending = True
        self._request.release()
        self._reply.acquire()
        self._pending = False
        status, value = self._box[0]
        self._box[0] = None
        if status == "ok":
            return value
        raise RemoteError(*value)

    def close(self, timeout: float = 5.0) -> None:
        if self._closed:
            return
        self._closed = True
        if self._pending and not self._reply.acquire(timeout=timeout):
            return  # the server is stuck in a request: leave its (daemon) thread be
        self._box[0] = None  # no batch: the server's signal to stop
        self._request.release()
        self._reply.acquire(timeout=timeout)


def open_channel(handler, name: str = "hardware"):
    """Start a server thread that answers each batch with ``handler(batch)``; return the mind's end.

    ``handler`` raises to report an error: its class name and message go back to the mind.
    """
    request, reply = _thread.allocate_lock(), _thread.allocate_lock()
    request.acquire()
    reply.acquire()
    box = [None]

    def serve(handler=handler):
        while True:
            request.acquire()
            batch = box[0]
            if batch is None:
                reply.release()
                return
            try:
                box[0] = ("ok", handler(batch))
            except Exception as e:  # to the mind, as data: it decides what an error means
                box[0] = ("err", (type(e).__name__, str(e)))
            reply.release()

    threading.Thread(target=serve, name=name, daemon=True).start()
    del handler
    return ChannelEnd(request, reply, box)
