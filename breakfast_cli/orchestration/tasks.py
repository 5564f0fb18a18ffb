"""The one task function: a robot setup or a teaching trial, in a world built for it alone.

A task carries everything its world is built from (catalog, scene, items, the world's
seed, the robot's options), so it gives the same result in this process, in a local
worker process or on a Dask worker on another machine.  Pictures the task takes come
back as bytes in the result; the caller writes them where they belong.

    result = run_task(Task("setup", seed=0, index=3, items=("milk", "cup"), world_seed=3, world=World(cat, scene)))
    result["outcome"]   # run_setup(...).to_json(): correct, objects, sim_seconds, wall_seconds
"""

from __future__ import annotations

import hashlib
import pickle
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.orchestration.blas import pin_blas_threads
from breakfast_cli.sessions.run_options import RunOptions

SETUP, TEACH, SURPRISE = "setup", "teach", "surprise"
KINDS = (SETUP, TEACH, SURPRISE)


@dataclass(frozen=True)
class World:
    """The household a task builds: the catalog and the scene (shipped by value, a few kB), and
    the perception model's directory when the store has its own (house/household.py; None: shipped)."""

    catalog: object
    scene: object
    model_dir: str | None = None
    site: object = None  # what the robot's mind starts with (house.site.Site; None: the household's own)


@dataclass(frozen=True)
class Task:
    kind: str  # setup (a protocol day) | teach (a --sim-place teaching trial) | surprise (Table III)
    seed: int  # the household history (protocol seed) it belongs to
    index: int  # the day, the taught breakfast's position in memory, or the surprise's number
    items: tuple[str, ...]
    world_seed: int  # seeds the world's jitter, lighting and sensor noise
    world: World = field(compare=False, repr=False)
    # how the robot is set up (sessions/run_options.py), handed to run_setup whole
    options: RunOptions = field(default_factory=RunOptions)
    capture: str | None = None  # None | "all" (every camera view) | "final" (the final table only)
    capture_dir: str | None = None  # where the caller writes the pictures, relative to its captures root
    # a video of the setup (.gif/.mp4), filmed and written by the worker that runs it: an absolute
    # path, so on a cluster at an address it must be on a filesystem the workers share
    video: str | None = None
    # an MCAP recording of the setup (.mcap, breakfast_cli.recording), likewise written by the worker
    record: str | None = None
    # a LeRobot episode of the setup (breakfast_cli.world.lerobot_recorder), staged in this directory by
    # the worker that runs it; the caller appends the staged episodes to the dataset in plan order
    lerobot: str | None = None

    @property
    def key(self) -> str:
        return f"{self.kind}/{self.seed}/{self.index}"

    @property
    def label(self) -> str:
        what = {SETUP: "day", TEACH: "teaching trial", SURPRISE: "surprise"}[self.kind]
        return f"seed {self.seed} {what} {self.index if self.kind != TEACH else self.index + 1}"


_detectors: dict[str, object] = {}


def cached_detector(catalog, model_dir: str | None = None):
    """The built-in detector (the shipped model, or ``model_dir``'s), loaded once per worker
    process (per catalog and model)."""
    from breakfast_cli.perception.detector import load_detector

    key = hashlib.sha256(pickle.dumps((catalog, model_dir))).hexdigest()
    if key not in _detectors:
        _detectors[key] = load_detector(None, catalog, Path(model_dir) if model_dir else None)
    return _detectors[key]


def run_task(task: Task) -> dict:
    """Run one task; raises whatever the setup raises (the runner reports it with the task's label)."""
    pin_blas_threads()  # before anything below imports numpy
    if task.kind == TEACH:
        return _teach(task)
    return _setup(task)


def _setup(task: Task) -> dict:
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import run_setup

    world = task.world
    detect = cached_detector(world.catalog, world.model_dir).detect
    video = Path(task.video) if task.video else None
    record = Path(task.record) if task.record else None
    episode = None
    if task.lerobot:
        from breakfast_cli.world.lerobot_recorder import EpisodeRecorder

        episode = EpisodeRecorder(Path(task.lerobot), task.items, task.world_seed)
    labels = {"items": ",".join(task.items), "seed": task.seed, "day": task.index, "kind": task.kind,
              "world_seed": task.world_seed, **task.options.to_json()}

    def run(captures):
        return lambda observers: run_setup(list(task.items), seed=task.world_seed, catalog=world.catalog,
                                           scene=world.scene, detect=detect, captures=captures, video=video,
                                           observers=observers, site=world.site, options=task.options)

    if task.capture is None:
        return {"outcome": setup_outcome(run(None), record, labels, episode), "captures": {}}
    with tempfile.TemporaryDirectory(prefix="breakfast-task-") as tmp:
        outcome = setup_outcome(run(Path(tmp)), record, labels, episode)
        pictures = {p.name: p.read_bytes() for p in sorted(Path(tmp).iterdir())
                    if p.is_file() and (task.capture == "all" or p.name == "dining-final.png")}
    return {"outcome": outcome, "captures": pictures}


def _teach(task: Task) -> dict:
    from breakfast_cli.sessions.teaching import see_sim_placement

    world = task.world
    opts = task.options
    robot = {"robot": opts.robot, "robot_seed": opts.robot_seed, "camera_correction": opts.correction}
    seen = see_sim_placement(world.scene, world.catalog, list(task.items), seed=task.world_seed,
                             detector=cached_detector(world.catalog, world.model_dir), site=world.site, **robot)
    return {"learning_error": bool(seen.learning_error), "seen": list(seen.seen)}


def write_captures(root: Path, task: Task, result: dict) -> None:
    """Write a task's pictures under ``root / task.capture_dir`` (on the machine that asked)."""
    pictures = result.get("captures") or {}
    if not pictures or task.capture_dir is None:
        return
    from breakfast_cli.base.outputs import os_error, write_file
    from breakfast_cli.orchestration.shard_schema import Fault, check_picture_name

    where = Path(root) / task.capture_dir
    try:
        where.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise os_error(where, exc) from None
    for name, data in pictures.items():
        try:  # a picture's name is a plain file name, or it is not written (merge checks shards first)
            check_picture_name(name, "picture")
        except Fault as exc:
            raise BreakfastError(f"{task.label}: {exc}") from None
        write_file(where / name, data, "--captures", durable=False)  # never a partial picture under its name
