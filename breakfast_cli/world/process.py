"""The world as a driver process: the household, the robot's Hardware, the scorer and the room's
cameras, served to a mind in another process over one socket.

    python -m breakfast_cli.world.process FD [EVENTS_FD]   # started by breakfast_cli.sessions.world_process

On the socket (a multiprocessing Connection on file descriptor FD), in order:

    ("setup", spec)        -> ("ok", {"told_start": (x, y, yaw), "site_files": {...} when spec
                              has no "site"})   build the world and the robot (and survey the site)
    ("port", batch)        -> ("ok", value) | ("err", (kind, message))   the Hardware's operations
                              (breakfast_cli.world.driver's list, nothing else), any number of times
    ("score", report)      -> ("ok", SetupResult)   the mind is done: observers finish, the final
                              picture, the scorer
    ("score_objects", (reports, believed)) -> ("ok", [ObjectOutcome JSON])   the requested objects
                              as the scorer sees them now (a Gymnasium env's reward)
    ("head_view", {"seed", "mode"}) -> ("ok", Frame)   the head camera rendered apart from the
                              robot's own frames, on a noise stream of its own (the env's picture)
    ("judge_camera", moments) -> ("ok", {"before", "after"})   a calibration judged at the robot's
                              stamps (world/calibration_judge.py)
    ("record", outcome)    -> ("ok", {"record": facts} | {"error": why})   the recording closed
                              with the caller's final outcome in its metadata
    ("discard", None)      -> ("ok", None)          the run failed: recordings leave no file
    ("close", None) or EOF -> the process exits

``spec``: {"site": a house.site.Site or None, "scene": a Scene or None, "scene_path": the scene
file the world loads when "scene" is None (None: the shipped household), "catalog" (None: the
shipped one), "seed", "robot", "robot_seed", "start": a pose, {"at": table name} or {"role": "dining"}
(that table's work pose) or None (the dock), "place_on_dining": objects the user sets on the dining table before
the robot starts, "keep_awake", "captures", "video", "record": RecordRequest | None, "live":
{"room_every": s} for a page's room view (events on EVENTS_FD), "info": the robot block's run
facts}.  The mind's process never imports this package: it gets a FetchPort over the socket
and, at the end, the scored outcome (breakfast_cli.port.outcome).
SIGINT is ignored here: the caller decides what an interrupt means and closes the socket.
"""

from __future__ import annotations

import signal
import sys
import time
from pathlib import Path


def _household(spec: dict):
    """(catalog, scene): the spec's, else loaded here from the files it names (the mind's process
    then never holds the scene)."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.scene import load_scene

    catalog = spec.get("catalog") or load_catalog()
    scene = spec.get("scene")
    if scene is None:
        scene = load_scene(spec.get("scene_path"), catalog=catalog)
    return catalog, scene


def _start(world, start):
    if isinstance(start, dict):  # {"at": a table's name} or {"role": "dining"}: where the user stood it
        table = world.scene.dining if start.get("role") == "dining" else world.table(start["at"])
        return tuple(table.approach)
    return world.scene.robot_start if start is None else start


def _build(spec: dict, events=None):
    import numpy as np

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
    if spec.get("live") and events is not None:
        from breakfast_cli.world.room_feed import RoomFeed

        observers.append(RoomFeed(lambda kind, data: events.send((kind, data)), spec["live"]["room_every"]))
    catalog, scene = _household(spec)
    ctx = open_world(scene, catalog, seed=spec["seed"])
    world = ctx.__enter__()
    if spec.get("keep_awake"):
        world.keep_awake()
    if spec.get("place_on_dining"):  # the user sets the table for the robot to look at
        world.place_on_dining(list(spec["place_on_dining"]), np.random.default_rng(spec["seed"]))
    start = _start(world, spec.get("start"))
    body, hw, log, _ = build_hardware(world, spec["robot"], spec["seed"], spec["robot_seed"], observers=observers,
                                      start=start)
    for obs in observers:
        obs.attach(world, body)
    run = {"ctx": ctx, "world": world, "body": body, "log": log, "observers": observers, "recorder": recorder,
           "mcap": mcap, "handle": _handler(hw)}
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
    for obs in run["observers"]:
        if obs is not run["recorder"] and obs is not run["mcap"] and hasattr(obs, "finish"):
            obs.finish()
    if spec.get("captures"):
        world.capture_dining(Path(spec["captures"]) / "dining-final.png", spec["seed"])
    from breakfast_cli.world.survey import site_error

    result = score(report, run["log"], world, {**spec["info"], "site": site_error(run["site"], world.scene)})
    result.video = film
    if run["mcap"] is not None:
        run["mcap"].finish()  # closed by a "record" request, with the outcome as the caller made it
    result.world_cpu_seconds = time.process_time()
    return result


def _score_objects(run: dict, body) -> list[dict]:
    from breakfast_cli.world.scoring import score_object

    reports, believed = body
    return [score_object(a, run["log"], run["world"], believed).to_json() for a in reports]


def _head_view(run: dict, body):
    from breakfast_cli.body.camera import CAMERA_MODES, CameraPose
    from breakfast_cli.world.camera import render_rgbd

    import dataclasses

    b = run["body"]
    pose = CameraPose.from_eye_forward_up(*b.true_camera_pose())
    frame = render_rgbd(b.client, pose, seed=list(body["seed"]), intrinsics=CAMERA_MODES[body["mode"]])
    return dataclasses.replace(frame, pose=None, label_mask=None)  # the picture, not where it was taken from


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


def serve(conn, events=None) -> None:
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
                    run, value = _build(spec, events)
                elif kind == "score":
                    value = _score(run, spec, body)
                    value.port_cpu_seconds = spent["port"]
                elif kind == "score_objects":
                    value = _score_objects(run, body)
                elif kind == "head_view":
                    value = _head_view(run, body)
                elif kind == "judge_camera":
                    from breakfast_cli.world.calibration_judge import judge_camera

                    value = judge_camera(run["log"], body)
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
    events = Connection(int(argv[1])) if len(argv) > 1 else None
    try:
        serve(conn, events)
    finally:
        conn.close()
        if events is not None:
            events.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
