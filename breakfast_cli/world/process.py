"""The world as a driver process: the household, the robot's Hardware, the scorer and the room's
cameras, served to a mind in another process over one socket.

    python -m breakfast_cli.world.process FD     # started by breakfast_cli.sessions.world_process

On the socket (a multiprocessing Connection on file descriptor FD), in order:

    ("setup", spec)        -> ("ok", {"told_start": (x, y, yaw), "site_files": {...} when spec
                              has no "site"})   build the world and the robot (and survey the site)
    ("port", batch)        -> ("ok", value) | ("err", (kind, message))   the Hardware's operations
                              (breakfast_cli.world.driver's list, nothing else), any number of times
    ("score", report)      -> ("ok", SetupResult)   the mind is done: observers finish, the final
                              picture, the scorer
    ("record", outcome)    -> ("ok", {"record": facts} | {"error": why})   the recording closed
                              with the caller's final outcome in its metadata
    ("discard", None)      -> ("ok", None)          the run failed: recordings leave no file
    ("close", None) or EOF -> the process exits

``spec``: {"site": a house.site.Site or None, "scene", "catalog", "seed", "robot", "robot_seed", "start", "captures", "video",
"record": RecordRequest | None, "info": the robot block's
run facts}.  The mind's process never imports this package: it gets a
FetchPort over the socket and, at the end, the scored outcome (breakfast_cli.port.outcome).
SIGINT is ignored here: the caller decides what an interrupt means and closes the socket.
"""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path


def _build(spec: dict):
    from breakfast_cli.world.driver import _handler
    from breakfast_cli.world.rig import build_hardware, told_start
    from breakfast_cli.world.world import open_world

    observers, recorder, mcap = [], None, None
    if spec.get("video"):
        from breakfast_cli.recording.video import open_video
        from breakfast_cli.world.recorder import Recorder

        recorder = Recorder(open_video(Path(spec["video"])))
        observers.append(recorder)
    if spec.get("record"):
        from breakfast_cli.recording.recorder import McapRecorder

        request = spec["record"]  # a breakfast_cli.recording.setup.RecordRequest
        mcap = McapRecorder(Path(request.path), request.labels)
        observers.append(mcap)
    ctx = open_world(spec["scene"], spec["catalog"], seed=spec["seed"])
    world = ctx.__enter__()
    start = world.scene.robot_start if spec.get("start") is None else spec["start"]
    body, hw, log, _ = build_hardware(world, spec["robot"], spec["seed"], spec["robot_seed"], observers=observers,
                                      start=start)
    for obs in observers:
        obs.attach(world, body)
    run = {"ctx": ctx, "world": world, "log": log, "observers": observers, "recorder": recorder, "mcap": mcap,
           "handle": _handler(hw)}
    hello = {"told_start": tuple(float(v) for v in told_start(start, spec["robot"], spec["seed"]))}
    if spec.get("site") is None:  # the mind has no site of its own: the household's, as its owner made it
        from breakfast_cli.house.site import parse_site
        from breakfast_cli.world.survey import survey_files

        hello["site_files"] = survey_files(world.scene)
        run["site"] = parse_site(hello["site_files"], "survey")
    else:
        run["site"] = spec["site"]
    return run, hello


def _score(run: dict, spec: dict, report):
    from breakfast_cli.world.scoring import score

    world = run["world"]
    film = run["recorder"].finish() if run["recorder"] is not None else None
    if spec.get("captures"):
        world.capture_dining(Path(spec["captures"]) / "dining-final.png", spec["seed"])
    from breakfast_cli.world.survey import site_error

    result = score(report, run["log"], world, {**spec["info"], "site": site_error(run["site"], world.scene)})
    result.video = film
    if run["mcap"] is not None:
        run["mcap"].finish()  # closed by a "record" request, with the outcome as the caller made it
    result.world_cpu_seconds = time.process_time()
    return result


def _close_record(run: dict, outcome: dict) -> dict:
    """The recording closed with the setup's outcome in its metadata: {"record"} or {"error"}."""
    from breakfast_cli.base.errors import BreakfastError

    mcap, run["mcap"] = run["mcap"], None
    if mcap is None:
        return {"error": "no recording was asked for"}
    try:
        return {"record": mcap.close(outcome)}
    except BreakfastError as e:  # the run stands; the caller says what became of its recording
        return {"error": str(e)}


def _discard(run: dict | None) -> None:
    if run is None:
        return
    for obs in run["observers"]:
        try:
            obs.discard()
        except Exception:  # noqa: BLE001 - discarding anyway
            pass


def _send(conn, reply) -> bool:
    try:
        conn.send(reply)
        return True
    except OSError:  # the caller went away (an interrupt): nothing is waiting for this
        return False


def serve(conn) -> None:
    run, spec = None, None
    spent = {"port": 0.0}  # CPU seconds spent receiving and answering port batches, not in them
    try:
        while True:
            t0 = time.thread_time()
            try:
                kind, body = conn.recv()
            except (EOFError, OSError):
                _discard(run)
                return
            try:
                if kind == "port":
                    t1 = time.thread_time()
                    try:
                        value = run["handle"](body)
                    finally:
                        t2 = time.thread_time()
                elif kind == "setup":
                    spec = body
                    run, value = _build(spec)
                elif kind == "score":
                    value = _score(run, spec, body)
                    value.port_cpu_seconds = spent["port"]
                elif kind == "record":
                    value = _close_record(run, body)
                elif kind == "discard":
                    _discard(run)
                    value = None
                elif kind == "close":
                    _send(conn, ("ok", None))
                    return
                else:
                    raise ValueError(f"the world's driver has no request '{kind}'")
                reply = ("ok", value)
            except Exception as e:  # to the caller, as data: its traceback stays here
                reply = ("err", (type(e).__name__, str(e)))
            if not _send(conn, reply):
                _discard(run)
                return
            if kind == "port":
                spent["port"] += time.thread_time() - t0 - (t2 - t1)
    finally:
        if run is not None:
            run["ctx"].__exit__(None, None, None)


def main(argv=None) -> int:
    from multiprocessing.connection import Connection

    argv = sys.argv[1:] if argv is None else argv
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    conn = Connection(int(argv[0]))
    try:
        serve(conn)
    finally:
        conn.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
