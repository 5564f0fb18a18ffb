"""The port's channel to a hardware driver in another process, over a socket.

    end = PipeEnd(conn)                # conn: a multiprocessing.connection.Connection
    reply = end.call(batch)            # batch: [(op, args), ...]; the last one's reply
    end.round_trips, end.cpu_seconds   # how many batches crossed, and this side's CPU seconds
                                       # spent sending and receiving them (a setup's cost figure)

It has ChannelEnd's interface (breakfast_cli.port.channel), so FetchPort works over either.
Each batch goes out as ("port", batch) and the driver answers ("ok", value) or ("err",
(kind, message)); whoever owns the connection may send other kinds of request on it between
batches (sessions/world_process.py: "score", "close").  Only plain data comes back: the
driver copies what it sends into floats, tuples, dicts, numpy arrays and camera Frames
(breakfast_cli.body.camera), so unpickling a reply imports nothing of the world.
"""

from __future__ import annotations

from breakfast_cli.port.channel import ChannelClosed, RemoteError

import time


class PipeEnd:
    __slots__ = ("_conn", "_closed", "round_trips", "cpu_seconds")

    def __init__(self, conn):
        self._conn = conn
        self._closed = False
        self.round_trips = 0
        self.cpu_seconds = 0.0

    def call(self, batch):
        if self._closed:
            raise ChannelClosed("the robot's hardware is switched off")
        t0 = time.thread_time()  # waiting for the reply costs this thread nothing; the copies do
        try:
            self._conn.send(("port", batch))
            status, value = self._conn.recv()
        except (EOFError, OSError) as e:
            self._closed = True
            raise ChannelClosed(f"the robot's hardware driver went away ({type(e).__name__})") from None
        self.cpu_seconds += time.thread_time() - t0
        self.round_trips += 1
        if status == "ok":
            return value
        raise RemoteError(*value)

    def close(self, timeout: float = 5.0) -> None:
        """The mind is done with the hardware; the connection itself belongs to whoever made it."""
        self._closed = True
