"""A private PyBullet DIRECT client (the world's, or the robot's own kinematic model's)."""

from __future__ import annotations


def connect_direct() -> int:
    """A new DIRECT client; pybullet's build-time banner (written to fd 2) is kept off the terminal."""
    import os
    import sys

    sys.stderr.flush()
    saved = os.dup(2)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        import pybullet as p

        client = p.connect(p.DIRECT)
        try:  # the banner sits in C's stdio buffer: flush it into /dev/null now
            import ctypes

            ctypes.CDLL(None).fflush(None)
        except (OSError, AttributeError):
            pass
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    if client < 0:
        raise RuntimeError("pybullet could not start a DIRECT client")
    return client
