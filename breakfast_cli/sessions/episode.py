"""One breakfast set up in simulation: build the world, hand the robot its hardware, score.

    from breakfast_cli.sessions.episode import run_setup, default_detector

    result = run_setup(items, seed=0)                    # realistic robot, scene as given
    result = run_setup(items, seed=0, catalog=cat, scene=scene, detect=default_detector(cat),
                       robot="ideal" | "realistic", recovery=True, robot_seed=0,
                       captures=Path("caps"), camera_correction=None | {...},
                       video=Path("run.gif") | Path("run.mp4"))   # world/recorder.py
    result.correct, result.objects, result.sim_seconds, result.wall_seconds, result.cpu_seconds, result.robot
    result.to_json()  # {"correct", "objects": [{item, delivered, pe, me, ge, user_fetch,
                      #   pose_error_m, note, attempts, perceived_error_m, recoveries}],
                      #  "sim_seconds", "wall_seconds", "timing": {wall_seconds, cpu_seconds},
                      #  "robot": {kind, household, robot_seed,
                      #   recovery, calibrated, localisation_error_m: {mean, max}, camera_error_m,
                      #   camera_mount_error_m},
                      #  "video": {path, format, frames, bytes} only when recorded}

    ex, body, log, info = executor_in(world, detect, seed=0, ...)   # the mind on its hardware,
                                      # for a caller that drives it step by step (breakfast_cli.env)

This is the only place that holds both sides (with breakfast_cli.env, which builds on it):
the World (bodies, physics, ground truth) and the robot's mind (breakfast_cli.robot.executor),
which gets a Hardware and nothing else.
Each run_setup builds its own DIRECT client and the robot's own model client.

Robots:
  realistic  base pose from wheel odometry with slip, corrected by a planar laser matched to
             the map; a head camera with a per-robot extrinsic error and head encoders with
             offsets and backlash (breakfast_cli.world.flaws, drawn from `robot_seed`)
  ideal      a motion-capture base pose and a flawless head: today's perfect self-knowledge,
             kept for comparison

`video`: a recorder (breakfast_cli.world.recorder) films the run from a fixed room camera,
with the robot's head view and its current step; it is fed by the body's stepping, the
Hardware's frames and the executor's narration, and feeds nothing back: the same seed gives
the same outcome with and without it.

`camera_correction` (breakfast_cli.robot.camera_correction; what `breakfast calibrate --sim`
stores) is handed to the realistic robot's mind, which corrects the camera pose it believes in
with it ("calibrated": true); the ideal robot has nothing to correct and ignores it.
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

from breakfast_cli.house.catalog import Catalog
from breakfast_cli.house.scene import Scene
from breakfast_cli.planning.planner import plan
from breakfast_cli.sessions.run_options import ROBOTS, RunOptions



def default_detector(catalog: Catalog | None = None):
    """The perception module's shipped detector's detect method."""
    from breakfast_cli.perception.detector import load_detector

    return load_detector(None, catalog).detect


def check_robot(kind: str) -> str:
    from breakfast_cli.base.errors import BreakfastError

    if kind not in ROBOTS:
        raise BreakfastError(f"unknown robot '{kind}' (choices: {', '.join(ROBOTS)})")
    return kind


def build_hardware(world, robot: str, seed: int, robot_seed: int, observers=(), start=None):
    """The robot's body and Hardware in a built world (breakfast_cli.world.rig), for the callers
    that hold both sides in one process."""
    from breakfast_cli.world.rig import build_hardware as build

    return build(world, robot, seed, robot_seed, observers=observers, start=start)


def told_start(start, robot: str, seed: int):
    """The start pose the robot is told (breakfast_cli.world.rig.told_start)."""
    from breakfast_cli.world.rig import told_start as told

    return told(start, robot, seed)


def surveyed_site(scene):
    """The household's site as its owner made it (breakfast_cli.world.survey), read back from its
    files as a mind reads a site directory."""
    from breakfast_cli.house.site import parse_site
    from breakfast_cli.world.survey import survey_files

    return parse_site(survey_files(scene), "survey")


def mind_localiser(world, robot: str, seed: int, start=None, site=None):
    """The mind's localiser on its site's map (default the household's surveyed site)."""
    from breakfast_cli.robot.estimator import make_localiser

    site = site or surveyed_site(world.scene)
    start = world.scene.robot_start if start is None else start
    return make_localiser(robot, site.mind_scene(), told_start(start, robot, seed), seed, grid=site.occupancy())


@contextlib.contextmanager
def robot_in(world, robot: str = "realistic", seed: int = 0, robot_seed: int = 0, start=None,
             camera_correction: dict | None = None):
    """(body, hardware, truth log, the robot's mind) in a built world, the body at `start`
    (default: the scene's dock): the mind (a Robot) gets only a port onto the hardware; the
    world side (tests, benches) keeps the Hardware.  The mind's model and the port are closed
    after."""
    from breakfast_cli.robot.robot import Robot
    from breakfast_cli.world.driver import serve_hardware

    check_robot(robot)
    body, hw, log, _ = build_hardware(world, robot, seed, robot_seed, start=start)
    port = serve_hardware(hw)
    try:
        site = surveyed_site(world.scene)
        mind = Robot(port, site.mind_scene(), mind_localiser(world, robot, seed, start, site=site),
                     camera_correction if robot == "realistic" else None)
    except BaseException:
        port.close()
        raise
    try:
        yield body, hw, log, mind
    finally:
        mind.close()
        port.close()


def executor_in(world, detect, seed: int = 0, robot: str = "realistic", recovery: bool = True,
                robot_seed: int = 0, captures: Path | None = None, camera_correction: dict | None = None,
                observers=()):
    """The robot's mind on a port onto its Hardware in a built world: (executor, body, truth
    log, robot info for the scorer).  `observers` (world/recorder.py, a GUI, a recording) are
    attached here and fed the robot's frames, sensor readings and what the mind publishes.
    The caller closes the executor with `close_executor`."""
    from breakfast_cli.house.resources import household_label
    from breakfast_cli.robot.executor import Executor
    from breakfast_cli.world.driver import serve_hardware

    check_robot(robot)
    scene = world.scene
    correction = camera_correction if robot == "realistic" else None
    info = {"kind": robot, "household": household_label(scene.source),
            "robot_seed": robot_seed if robot == "realistic" else None, "recovery": recovery,
            "calibrated": correction is not None}
    body, hw, log, _ = build_hardware(world, robot, seed, robot_seed, observers=observers)
    for obs in observers:
        if hasattr(obs, "attach"):
            obs.attach(world, body)
    port = serve_hardware(hw)
    try:
        from breakfast_cli.world.survey import site_error

        site = surveyed_site(scene)
        info["site"] = site_error(site, scene)
        ex = Executor(port, site.mind_scene(), world.catalog, detect, mind_localiser(world, robot, seed, site=site),
                      seed=seed, recovery=recovery, captures=Path(captures) if captures else None,
                      camera_correction=correction)
    except BaseException:
        port.close()
        raise
    return ex, body, log, info


def close_executor(ex) -> None:
    """Close the mind's model and switch its port off."""
    try:
        ex.close()
    finally:
        ex.hw.close()


def execute_in(world, steps, detect, seed: int = 0, robot: str = "realistic", recovery: bool = True,
               robot_seed: int = 0, captures: Path | None = None, camera_correction: dict | None = None,
               video: Path | None = None, observers=()):
    """Run the robot on `steps` in a built world and score it (the world stays open); with
    `video`, a recorder films it into that file; `observers` watch (executor_in)."""
    from breakfast_cli.world.scoring import score

    cpu0 = time.thread_time()
    recorder = None
    observers = list(observers)
    if video is not None:
        from breakfast_cli.recording.video import open_video
        from breakfast_cli.world.recorder import Recorder

        recorder = Recorder(open_video(Path(video)))
        observers.append(recorder)
    ex, _, log, info = executor_in(world, detect, seed=seed, robot=robot, recovery=recovery, robot_seed=robot_seed,
                                   captures=captures, camera_correction=camera_correction, observers=observers)
    try:
        report = ex.execute(steps)
        hardware_cpu = ex.hw.compute_seconds()
    except BaseException:
        for obs in observers:
            if hasattr(obs, "discard"):
                obs.discard()
        raise
    finally:
        close_executor(ex)
    film = recorder.finish() if recorder is not None else None
    for obs in observers:
        if obs is not recorder and hasattr(obs, "finish"):
            obs.finish()
    if captures:
        world.capture_dining(Path(captures) / "dining-final.png", seed)
    result = score(report, log, world, info)
    result.video = film
    result.cpu_seconds = time.thread_time() - cpu0 + hardware_cpu
    result.hardware_cpu_seconds = hardware_cpu
    return result


def _split_observers(observers):
    """(mind-side watchers, world-side requests, in-process observers).  A watcher of what the
    mind publishes and sees (a terminal's step line, a page's live view: on_publish, on_frame)
    stays with the mind, and one that asks for the world's room feed (``live``: a page's room
    view) gets the world's events over a second socket; a RecordRequest is made on the world's
    side; an observer that wants the world itself (``attach``, or the sensors' raw stream
    ``on_sensor``: a video, a LeRobot episode) keeps the run in one process."""
    from breakfast_cli.recording.setup import RecordRequest

    mind, requests, world = [], [], []
    for obs in observers:
        if isinstance(obs, RecordRequest):
            requests.append(obs)
        elif any(hasattr(obs, m) for m in ("attach", "on_sensor")):
            world.append(obs)
        else:
            mind.append(obs)
    return mind, requests, world


def run_setup(items, seed: int = 0, catalog: Catalog | None = None, scene: Scene | None = None, detect=None,
              captures: Path | None = None, robot: str = "realistic", recovery: bool = True,
              robot_seed: int = 0, camera_correction: dict | None = None, video: Path | None = None,
              observers=(), site=None, options: RunOptions | None = None):
    """Plan, build the household (seeded), run the robot, score: the one executor of a setup,
    returning a typed SetupResult (its JSON is made by whoever prints or ships it).  The world
    runs in a driver process of its own (breakfast_cli.sessions.world_process) and this process
    is the mind's; an observer that attaches to the world itself (a video, a LeRobot episode)
    keeps both in this process.  ``site`` (breakfast_cli.house.site.Site): what the mind starts
    with; default the household's, as its owner made it.  ``options`` (RunOptions): how the
    robot is set up, decided once; without it, from ``robot``, ``recovery``, ``robot_seed`` and
    ``camera_correction``."""
    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.resources import DEFAULT_SCENE
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.house.site import shipped_site

    if options is None:
        options = RunOptions(robot, recovery, robot_seed, camera_correction)
    w0, cpu0 = time.monotonic(), time.thread_time()
    catalog = catalog or load_catalog()
    items = list(catalog.canonical(items))
    mind_watchers, requests, in_process = _split_observers(observers)
    if scene is None and not in_process:  # the shipped household: only the world's process reads its scene
        site = site or shipped_site(DEFAULT_SCENE)
    if scene is None and (in_process or site is None):
        scene = load_scene(catalog=catalog)
    plan(items, catalog, scene if scene is not None else site.mind_scene())  # a bad request fails here
    detect = detect or default_detector(catalog)
    if in_process:
        steps = plan(items, catalog, scene)
        result = _run_in_process(items, steps, seed, catalog, scene, detect, captures, options, video, observers,
                                 requests)
        result.wall_seconds = time.monotonic() - w0
        # this thread (world building, the mind) and the hardware's server thread: the setup's
        # compute however many other threads its process runs (a Dask worker's, a pool's)
        result.cpu_seconds = time.thread_time() - cpu0 + result.hardware_cpu_seconds
        return result
    return _run_apart(items, seed, catalog, scene, detect, captures, options, video, mind_watchers,
                      requests[0] if requests else None, site=site, clocks=(w0, cpu0))


def robot_info(scene, robot: str, robot_seed: int, recovery: bool, calibrated: bool) -> dict:
    """The run's facts in the outcome's "robot" block (the scorer adds its belief errors);
    ``scene``: the Scene or its file's path."""
    from breakfast_cli.house.resources import household_label

    return {"kind": robot, "household": household_label(getattr(scene, "source", scene)),
            "robot_seed": robot_seed if robot == "realistic" else None, "recovery": recovery,
            "calibrated": calibrated}


def _run_apart(items, seed, catalog, scene, detect, captures, options: RunOptions, video, watchers, record,
               site=None, clocks=None):
    """The mind here, the world in its driver process; the scored outcome comes back as data.
    The mind works from its site (``site``, or the household's as its owner made it), never
    the scene, which only the world's process builds from."""
    from breakfast_cli.robot.estimator import make_localiser
    from breakfast_cli.robot.executor import Executor
    from breakfast_cli.sessions.world_process import WorldProcess

    from breakfast_cli.house.resources import DEFAULT_SCENE

    robot, correction = options.robot, options.correction
    info = robot_info(scene if scene is not None else DEFAULT_SCENE, robot, options.robot_seed, options.recovery,
                      options.calibrated)
    live = [w for w in watchers if getattr(w, "live", None)]  # a page's room feed, from the world

    def on_event(kind, data):
        for w in live:
            w.on_world_event(kind, data)

    with WorldProcess(events=on_event if live else None) as wp:
        told, site = wp.setup(scene=scene, catalog=catalog, seed=seed, robot=robot, robot_seed=options.robot_seed,
                              start=None, captures=str(captures) if captures else None,
                              video=str(video) if video else None, record=record, info=info, watchers=watchers,
                              site=site, live=live[0].live if live else None)
        port = wp.port
        try:
            house = site.mind_scene()
            ex = Executor(port, house, catalog, detect,
                          make_localiser(robot, house, told, seed, grid=site.occupancy()), seed=seed,
                          recovery=options.recovery, captures=Path(captures) if captures else None,
                          camera_correction=correction)
        except BaseException:
            port.close()
            raise
        try:
            report = ex.execute(plan(items, catalog, house))  # the site's tables: the scene's names
        except BaseException:
            for obs in watchers:
                if hasattr(obs, "discard"):
                    obs.discard()
            raise
        finally:
            close_executor(ex)
        for obs in watchers:
            if hasattr(obs, "finish"):
                obs.finish()
        result = wp.score(report)
        result.round_trips = wp.round_trips
        result.port_cpu_seconds = (result.port_cpu_seconds or 0.0) + wp.port_cpu_seconds
        w0, cpu0 = clocks if clocks is not None else (time.monotonic(), time.thread_time())
        result.wall_seconds = time.monotonic() - w0
        result.mind_cpu_seconds = time.thread_time() - cpu0
        result.hardware_cpu_seconds = result.world_cpu_seconds
        result.cpu_seconds = result.mind_cpu_seconds + result.world_cpu_seconds
        if record is not None:  # the outcome as it is printed goes into the file's metadata
            closed = wp.close_record(result.to_json())
            result.record, result.record_error = closed.get("record"), closed.get("error")
    return result


def _run_in_process(items, steps, seed, catalog, scene, detect, captures, options: RunOptions, video, observers,
                    requests):
    """Both sides in this process, for an observer that needs the world's objects (a GUI's
    live view); a RecordRequest becomes a McapRecorder beside them, as the driver makes it."""
    from breakfast_cli.base.errors import BreakfastError
    from breakfast_cli.recording.setup import RecordRequest
    from breakfast_cli.world.world import open_world

    observers = [o for o in observers if not isinstance(o, RecordRequest)]
    rec = None
    if requests:
        from breakfast_cli.recording.recorder import McapRecorder

        rec = McapRecorder(Path(requests[0].path), requests[0].labels)
        observers.append(rec)
    try:
        with open_world(scene, catalog, seed=seed) as world:
            result = execute_in(world, steps, detect, seed=seed, robot=options.robot, recovery=options.recovery,
                                robot_seed=options.robot_seed, captures=captures,
                                camera_correction=options.correction, video=video, observers=observers)
        if rec is not None:
            try:
                result.record = rec.close(result.to_json())
            except BreakfastError as e:  # the run stands; setup_outcome says what became of its recording
                result.record_error = str(e)
    except BaseException:
        if rec is not None:
            rec.discard()
        raise
    return result
