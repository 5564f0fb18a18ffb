"""A setup's "cpu_seconds": its own thread and its world's driver process, not its process's other threads."""

from __future__ import annotations

import threading
import time

import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped


@pytest.mark.slow
def test_cpu_seconds_count_the_setup_and_its_hardware_not_a_busy_neighbour_thread():
    """On a worker another task (or the worker's own machinery) may run in another thread of
    the same process: its CPU must not be billed to this setup."""
    from breakfast_cli.sessions.episode import run_setup

    stop, burnt = threading.Event(), []

    def burn():  # a neighbour in the same process, busy the whole time
        t0 = time.thread_time()
        while not stop.is_set():
            sum(range(1000))
        burnt.append(time.thread_time() - t0)

    neighbour = threading.Thread(target=burn)
    c0 = time.process_time()
    neighbour.start()
    try:
        result = run_setup(["cup"], seed=2, robot="ideal")
    finally:
        stop.set()
        neighbour.join()
    process = time.process_time() - c0
    assert result.cpu_seconds > result.hardware_cpu_seconds > 0  # the physics ran in the world's process
    assert result.hardware_cpu_seconds == result.world_cpu_seconds
    assert result.cpu_seconds == pytest.approx(result.mind_cpu_seconds + result.world_cpu_seconds)
    assert burnt[0] > 0.1
    # everything this process spent, less the neighbour's share, bounds the mind's part
    assert result.mind_cpu_seconds <= process - burnt[0] + 0.05
    assert result.to_json()["timing"]["cpu_seconds"] == round(result.cpu_seconds, 2)
