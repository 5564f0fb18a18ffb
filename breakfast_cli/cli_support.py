"""What every command module shares: the app state, error handling, output helpers,
and the validators every option goes through before a command's body runs.

Validators (reuse them for new options: ``--robot-seed``, ``--video``, ``--shard``, ...)
-----------------------------------------------------------------------------------------
Each raises BreakfastError (one line, exit 2) naming the option and the bound:

* ``check_seed(value, name="--seed")``: None or an integer 0 <= seed <= MAX_SEED (2**32 - 1:
  numpy's and random's seeds, and ``seed * 1000 + day`` stays exact);
* ``check_count(name, value, cap, minimum=1)``: an integer in [minimum, cap];
* ``check_float(name, value, lo, hi)``: a finite number in [lo, hi] (NaN and inf refused);
* ``parse_seed_range(text, name="--seeds", cap=MAX_SEEDS)``: "A..B", "N" or "A,B,C" -> seeds,
  each a valid seed, no seed twice, at most ``cap`` of them (checked before a list is built);
* ``check_output_dir(path, name)``: a directory that exists or can be created, and is writable
  (probed with a temporary entry that is removed at once: os.access is no answer for root
  under /proc), never an existing file, every name at most 255 bytes;
* ``check_output_file(path, name)``: a file whose directory exists and is writable, not a
  directory, not a device, FIFO or socket (but /dev/null, which discards: outputs.py), its
  name at most 255 bytes.

``command()`` applies them before the body runs: every numeric option by its parameter name
(``OPTION_BOUNDS``: a new option named ``robot_seed``, ``shard`` or ``images`` is covered by
adding one line there), and output paths declared per command with
``@command(app, "capture", outputs={"out": "dir"})`` (``"file"`` for a file; ``"video"`` for
a video file: a known extension and, for .mp4, its extra installed; ``"video-dir"`` for a
directory of videos; ``"record"`` and ``"record-dir"`` likewise for MCAP recordings).  The caps are documented in the README ("Limits").
"""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import typer

from breakfast_cli.errors import BreakfastError, TasksFailed


DEFAULT_SETUP = {"robot": "realistic", "recovery": True, "robot_seed": 0}


@dataclass
class AppState:
    """Global options, with the catalog, scene and store loaded on first use.

    ``bound``: the store's household (household.py) decides the catalog, scene and
    perception model unless an option says otherwise.  Commands that do not work on the
    user's store (``reproduce``: the paper's presets; ``simulate-days`` without --home or
    $BREAKFAST_HOME: a temporary store) use an unbound state: the options, else the shipped files."""

    home_option: Path | None = None  # --home as given (None: env var or platform dir)
    catalog_path: Path | None = None  # --catalog as given
    scene_path: Path | None = None  # --scene as given
    household_option: str | None = None  # --household NAME (a shipped scene), as given
    bound: bool = True
    model_dir_override: Path | None = None  # a temporary store running for a bound one uses its model
    durable: bool = True  # False for temporary stores: no fsync (store.py)
    _cache: dict = field(default_factory=dict)
    # how --sim runs set up: run_setup's robot keywords (see apply_sim_options)
    setup_options: dict = field(default_factory=lambda: dict(DEFAULT_SETUP))

    @property
    def home(self) -> Path:
        from breakfast_cli.store import default_home

        return self.home_option if self.home_option is not None else default_home()

    @property
    def home_given(self) -> str | None:
        """Who chose the store: "--home", "$BREAKFAST_HOME" (it stands in for --home on every
        command), or None (the platform's data dir, which simulate-days does not use: it runs in a
        temporary store then)."""
        from breakfast_cli.store import ENV_HOME

        if self.home_option is not None:
            return "--home"
        return f"${ENV_HOME}" if os.environ.get(ENV_HOME) else None

    @property
    def store(self):
        if "store" not in self._cache:
            from breakfast_cli.store import Store

            store = Store(self.home, durable=self.durable)
            store.before_first_write = self._record_household
            self._cache["store"] = store
        return self._cache["store"]

    @property
    def record(self) -> dict | None:
        """The store's household record (None when unbound or not recorded yet)."""
        if not self.bound:
            return None
        if "record" not in self._cache:
            from breakfast_cli.household import read_record

            self._cache["record"] = read_record(self.store)
        return self._cache["record"]

    @property
    def catalog(self):
        if "catalog" not in self._cache:
            from breakfast_cli.household import load_catalog_for

            self._cache["catalog"] = load_catalog_for(self.store if self.bound else None, self.record, self.catalog_path)
        return self._cache["catalog"]

    @property
    def scene_choice(self):
        from breakfast_cli.household import resolve_scene_path

        return resolve_scene_path(self.store if self.bound else None, self.record, self.scene_path, self.household_option)

    @property
    def scene(self):
        if "scene" not in self._cache:
            from breakfast_cli.household import load_scene_for

            self._cache["scene"] = load_scene_for(self.scene_choice, self.catalog)
        return self._cache["scene"]

    @property
    def model_dir(self) -> Path | None:
        """The perception model to use: the store's own when it has one (None: the shipped model)."""
        if self.model_dir_override is not None or not self.bound:
            return self.model_dir_override
        from breakfast_cli.household import model_dir_of

        return model_dir_of(self.store)

    def train_hint(self) -> str:
        return f"train one for this household with `breakfast --home {self.home} perception train`"

    def detector(self, spec: str | None = None, label_map: str | None = None):
        """The detector a --sim command or perception teaching uses (the store's model when there is one)."""
        from breakfast_cli.perception.detector import load_detector

        return load_detector(spec, self.catalog, self.model_dir, retrain=self.train_hint(), label_map=label_map)

    def memory(self):
        """The taught breakfasts (validated)."""
        from breakfast_cli.memory import episodic

        try:
            return episodic.load(self.store, self.catalog)
        except BreakfastError as exc:
            if "unknown object" in str(exc) and self.bound and self.record is None:
                raise BreakfastError(f"{exc} (was this store taught with --catalog FILE? pass it again)") from None
            raise

    def _record_household(self, store) -> None:
        """Before a store's first write: remember its catalog and scene (household.py)."""
        from breakfast_cli.household import FILE, load_scene_for, make_record, resolve_catalog_path, write_record
        from breakfast_cli.memory import episodic

        if store.path(FILE).exists():
            return
        catalog = self.catalog
        scene_choice = self.scene_choice
        if scene_choice.explicit:
            load_scene_for(scene_choice, catalog)  # a scene given for this store must fit its catalog
        if store.path(episodic.FILE).exists():  # a store from before records: only a catalog that reads it
            try:
                episodic.load(store, catalog)
            except BreakfastError:
                return
        catalog_choice = resolve_catalog_path(store if self.bound else None, self.record, self.catalog_path)
        record, copies = make_record(catalog_choice, scene_choice)
        write_record(store, record, copies)
        self._cache["record"] = record

    def remember_household(self) -> None:
        """Record the household now (a command that writes into the store other than through it)."""
        with self.store.locked():
            self._record_household(self.store)

    def detached(self) -> "AppState":
        """The same options, not bound to the store's household."""
        return AppState(self.home_option, self.catalog_path, self.scene_path, self.household_option, bound=False,
                        setup_options=dict(self.setup_options))

    def with_home(self, home: Path) -> "AppState":
        """The same household and robot options over another store (e.g. a temporary one)."""
        return AppState(home, Path(self.catalog.source), self.scene_choice.path, None, bound=False,
                        model_dir_override=self.model_dir, durable=False,
                        _cache={k: v for k, v in self._cache.items() if k in ("catalog", "scene")},
                        setup_options=dict(self.setup_options))


def get_state(ctx: typer.Context) -> AppState:
    root = ctx.find_root()
    if not isinstance(root.obj, AppState):
        root.obj = AppState()
    return root.obj


def fail(message: str) -> None:
    """Print a one-line error and exit 2."""
    from breakfast_cli.text import one_line

    typer.echo(f"error: {one_line(message)}", err=True)
    raise typer.Exit(2)


def command(app: typer.Typer, name: str | None = None, outputs: dict[str, str] | None = None, **kwargs):
    """app.command() that checks every option first (OPTION_BOUNDS by parameter name, the
    ``outputs`` paths as "dir" or "file") and turns a BreakfastError into one line on stderr
    and exit 2."""

    def decorate(fn):
        @functools.wraps(fn)
        def wrapper(*args, **kw):
            try:
                check_options(kw, outputs or {})
                return fn(*args, **kw)
            except BreakfastError as exc:
                fail(str(exc))
            except TasksFailed as exc:
                for line in exc.lines:
                    typer.echo(f"  {line}", err=True)
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(exc.exit_code) from None
            except KeyboardInterrupt:  # Ctrl-C: work unwound (atomic writes removed their temporaries)
                typer.echo("interrupted", err=True)
                raise typer.Exit(130) from None
            except OSError as exc:  # the last net: a file fault no check above foresaw is one line, not a traceback
                where = f"{exc.filename}: " if exc.filename else ""
                fail(f"{where}{exc.strerror or type(exc).__name__}")

        return app.command(name, **kwargs)(wrapper)

    return decorate


def emit_json(obj) -> None:
    sys.stdout.write(json.dumps(obj, indent=2) + "\n")


def console():
    from rich.console import Console

    return Console()


def titled_table(title: str, **kwargs):
    """A rich Table at least as wide as its title: rich wraps a title to the table's width, so a
    narrow table split its title mid-phrase even in 80 columns (the console still caps the width)."""
    from rich.table import Table

    return Table(title=title, min_width=len(title), **kwargs)


@contextlib.contextmanager
def progress_bar(total: int, label: str, quiet: bool):
    """A rich progress bar on a terminal; nothing when quiet (--json) or not a terminal.

    Yields ``tick(description=None)``: advance by one, and relabel the bar when given."""
    con = console()
    if quiet or not con.is_terminal:
        yield lambda description=None: None
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn, TimeRemainingColumn

    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), TimeRemainingColumn(), console=con, transient=True) as bar:
        task = bar.add_task(label, total=total)

        def tick(description: str | None = None) -> None:
            bar.update(task, advance=1, **({"description": description} if description else {}))

        yield tick


class _Quiet:
    """sim_status when nothing is shown: no observer, no output."""

    observers: tuple = ()

    def update(self, text: str) -> None:
        pass


class _StepLine:
    """A spinner on stderr with the robot's current step ("pick milk"): an observer of the run
    (episode.py), fed the narration the executor publishes; it feeds nothing back."""

    def __init__(self, status, label: str):
        self._status, self._label = status, label
        self.observers = (self,)

    def update(self, text: str) -> None:
        from rich.markup import escape

        self._status.update(escape(f"{self._label}: {text}"))

    def on_publish(self, sim_time: float, topic: str, data) -> None:
        if topic == "narration":
            self.update(f"{data.get('text', '') if isinstance(data, dict) else data} ({sim_time:.0f} simulated s)")


@contextlib.contextmanager
def sim_status(label: str, quiet: bool):
    """A step line for one simulated setup (serve --sim, surprise --sim), seconds of silence
    otherwise: on stderr, only when stderr is a terminal and not quiet (--json).  Yields an
    object with ``update(text)`` and ``observers`` to hand to the run."""
    from rich.console import Console

    con = Console(stderr=True)
    if quiet or not con.is_terminal:
        yield _Quiet()
        return
    with con.status(f"{label}: building the household", spinner="dots") as status:
        yield _StepLine(status, label)


def split_items(text: str) -> list[str]:
    """'milk, cup' -> ['milk', 'cup'] (empty pieces kept so validation can name them)."""
    return [piece.strip() for piece in text.split(",")]


from breakfast_cli.limits import (  # noqa: E402  (re-exported: commands import the caps from here)
    MAX_COUNT, MAX_DAYS, MAX_IMAGES, MAX_JITTER, MAX_SAMPLES, MAX_SEED, MAX_SEEDS, MAX_SIM_SEEDS, MAX_VIEWS,
    MAX_WORKERS, NAME_MAX, PATH_MAX,
)

# parameter name -> (check, bound): applied by command() to every command that has the option
OPTION_BOUNDS = {
    "seed": ("seed", None),
    "robot_seed": ("robot_seed", None),
    "count": ("count", MAX_COUNT),
    "samples": ("count", MAX_SAMPLES),
    "loo_samples": ("count", MAX_SAMPLES),
    "days": ("count", MAX_DAYS),
    # stm_days: memory.stm.check_k (the same cap, with the message users know)
    "stm_every": ("count", MAX_DAYS),
    "workers": ("count", MAX_WORKERS),
    "images": ("count", MAX_IMAGES),
    "views": ("count", MAX_VIEWS),
    "jitter": ("float", MAX_JITTER),
}


def _flag(param: str) -> str:
    return "--" + param.replace("_", "-")


def check_seed(value, name: str = "--seed") -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise BreakfastError(f"{name} must be a whole number from 0 to {MAX_SEED} (got {value})")
    return value


def check_count(name: str, value, cap: int, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise BreakfastError(f"{name} must be at least {minimum} (a whole number; got {value})")
    if value > cap:
        raise BreakfastError(f"{name} must be at most {cap} (got {value})")
    return value


def check_float(name: str, value, lo: float, hi: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise BreakfastError(f"{name} must be a number (got {value!r})") from None
    if not math.isfinite(v) or not lo <= v <= hi:
        raise BreakfastError(f"{name} must be a finite number from {lo:g} to {hi:g} (got {value})")
    return v


def check_options(values: dict, outputs: dict[str, str]) -> None:
    """Every bounded option and declared output path of one command invocation."""
    for param, value in values.items():
        if value is None or param not in OPTION_BOUNDS:
            continue
        kind, cap = OPTION_BOUNDS[param]
        if kind == "seed":
            check_seed(value, _flag(param))
        elif kind == "robot_seed":
            check_robot_seed(value)
        elif kind == "count":
            check_count(_flag(param), value, cap)
        else:
            check_float(_flag(param), value, 0.0, cap)
    for param, kind in outputs.items():
        if values.get(param) is None:
            continue
        if kind in ("video", "video-dir"):  # breakfast_cli.video: a known format, .mp4's extra installed
            from breakfast_cli.video import check_video_dir, check_video_file

            (check_video_file if kind == "video" else check_video_dir)(Path(values[param]), _flag(param))
        elif kind in ("record", "record-dir"):  # breakfast_cli.recording: .mcap, the [record] extra installed
            from breakfast_cli.recording.files import check_record_target

            check_record_target(Path(values[param]), kind, _flag(param))
        else:
            (check_output_dir if kind == "dir" else check_output_file)(Path(values[param]), _flag(param))


def parse_seed_range(text: str, name: str = "--seeds", cap: int = MAX_SEEDS) -> list[int]:
    """'0..4' -> [0, 1, 2, 3, 4]; '3' -> [3]; '1,5,7' -> [1, 5, 7]; bounded before a list is built."""
    shape = BreakfastError(f"{name} must look like A..B, N or A,B,C (got '{text[:40]}')")
    try:
        if ".." in text:
            lo, hi = (int(p) for p in text.split("..", 1))
            if hi < lo:
                raise BreakfastError(f"{name} must look like A..B with A <= B (got '{text[:40]}')")
            bounds = (lo, hi)
        else:
            seeds = [int(p) for p in text.split(",")]
            bounds = (min(seeds), max(seeds))
    except ValueError:
        raise shape from None
    for s in bounds:
        check_seed(s, f"each seed of {name}")
    n = bounds[1] - bounds[0] + 1 if ".." in text else len(seeds)
    if n > cap:
        raise BreakfastError(f"{name} holds {n} seeds; at most {cap}")
    if ".." in text:
        return list(range(bounds[0], bounds[1] + 1))
    from breakfast_cli.errors import twice

    doubled = twice(seeds)
    if doubled:
        raise BreakfastError(f"{name}: seed {doubled[0]} is listed twice")
    return seeds


def check_path_names(path: Path, name: str) -> None:
    """No NUL, no name over NAME_MAX bytes, no path over PATH_MAX bytes (else OSError deep inside)."""
    text = str(path)
    if "\x00" in text:
        raise BreakfastError(f"{name} must not contain a NUL character")
    if len(os.fsencode(text)) > PATH_MAX:
        raise BreakfastError(f"{name}: the path is longer than {PATH_MAX} bytes")
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise BreakfastError(f"{name}: the name '{part[:24]}...' is longer than {NAME_MAX} bytes")


def _nearest_existing(path: Path) -> Path:
    p = path.absolute()
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def _probe_dir(where: Path, name: str, path: Path) -> None:
    """Create and remove a temporary entry in ``where``: the one honest writability test."""
    import tempfile

    try:
        probe = tempfile.mkdtemp(prefix=".breakfast-probe-", dir=where)
        os.rmdir(probe)
    except OSError as exc:
        raise BreakfastError(f"{name} {path}: cannot write in {where} ({exc.strerror or exc})") from None


def check_output_dir(path: Path, name: str) -> Path:
    """A directory that exists or can be created (with its parents), and can be written."""
    path = Path(path)
    check_path_names(path, name)
    if path.exists():
        if not path.is_dir():
            raise BreakfastError(f"{name} {path} exists and is not a directory")
        _probe_dir(path, name, path)
        return path
    base = _nearest_existing(path)
    if not base.is_dir():
        raise BreakfastError(f"{name} {path}: {base} is not a directory")
    _probe_dir(base, name, path)
    return path


def check_output_file(path: Path, name: str) -> Path:
    """A file in an existing, writable directory; not a directory itself."""
    from breakfast_cli.outputs import check_target

    path = Path(path)
    check_path_names(path, name)
    check_target(path, name)  # a device, FIFO, socket (but /dev/null), directory or dangling link: refused
    parent = path.absolute().parent
    if not parent.is_dir():
        raise BreakfastError(f"{name} {path}: directory {parent} does not exist")
    if os.path.lexists(path):
        try:  # O_NONBLOCK: a FIFO without a reader fails at once instead of blocking
            os.close(os.open(path, os.O_WRONLY | os.O_APPEND | getattr(os, "O_NONBLOCK", 0)))
        except OSError as exc:
            raise BreakfastError(f"{name} {path}: cannot write it ({exc.strerror or exc})") from None
        from breakfast_cli.outputs import is_devnull

        if is_devnull(path):
            return path
        parent = Path(os.path.realpath(path)).parent  # the file is replaced by a rename in its directory
    _probe_dir(parent, name, path)
    return path


# The simulated robot's options, shared by every --sim command and the robot tables.
from breakfast_cli import completion  # noqa: E402  (light: the completers import what they read lazily)

ROBOT_OPTION = typer.Option("realistic", "--robot", autocompletion=completion.choices(completion.ROBOTS), help="realistic (estimates its own pose; a per-robot camera "
                            "mount error) or ideal (perfect self-knowledge, for comparison).")
HOUSEHOLD_OPTION = typer.Option(None, "--household", autocompletion=completion.households, help="Shipped household: tidy (default) or cluttered "
                                "(distractors, occlusion, tight spacing); --scene FILE for your own.")
ROS_OPTION = typer.Option(False, "--ros", help="Have the robot at $ROS_MASTER_URI lay the table over ROS 1 (a Fetch, "
                          "or `breakfast ros-driver`; docs/ros.md).")
DRY_RUN_OPTION = typer.Option(False, "--dry-run", help="With --ros: connect, read the sensors, plan, and print what would "
                              "be sent, sending nothing.")
YES_OPTION = typer.Option(False, "--yes", help="With --ros: move without asking for a confirmation on the terminal first.")


def check_ros_flags(ros: bool, sim: bool, dry_run: bool, yes: bool, robot: str, captures=None, video=None,
                    record=None) -> None:
    """--ros and its companions, before any work."""
    if ros and sim:
        raise BreakfastError("--ros and --sim exclude each other (--ros drives a robot over ROS; --sim the in-process one)")
    if not ros and (dry_run or yes):
        raise BreakfastError(f"{'--dry-run' if dry_run else '--yes'} needs --ros")
    if ros and robot != "realistic":
        raise BreakfastError("--ros drives a real (or simulated) Fetch: --robot ideal has no motion-capture room there")
    if ros and (captures is not None or video is not None or record is not None):
        flag = "--captures" if captures is not None else "--video" if video is not None else "--record"
        raise BreakfastError(f"{flag} needs --sim (over ROS, record with rosbag)")


RECOVERY_OPTION = typer.Option(True, "--recovery/--no-recovery", help="Retry (after a fresh look) an empty pick, "
                               "a drop or a bad set-down.")
ROBOT_SEED_OPTION = typer.Option(0, "--robot-seed", help="Which realistic robot (its calibration flaws are drawn "
                                 "from this, like a serial number).")


def check_robot_seed(value) -> int:
    """--robot-seed: a seed like any other (MAX_SEED), in the words its tests know."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise BreakfastError(f"--robot-seed must be an integer from 0 to {MAX_SEED} (got {value})")
    return value


def apply_sim_options(state: AppState, robot: str, household: str | None, recovery: bool, robot_seed: int,
                      sim: bool = True) -> None:
    """Check the robot options and put them (and the household's scene) on the state; for a
    run of the realistic robot (`sim`), the store's camera calibration too (calibration_file)."""
    from breakfast_cli.household import resolve_scene_path

    if robot not in completion.ROBOTS:
        raise BreakfastError(f"unknown robot '{robot}' (choices: realistic, ideal)")
    if household is not None:
        resolve_scene_path(None, None, state.scene_path, household)  # the one place --household is checked
        state.household_option = household
        state._cache.pop("scene", None)
    check_robot_seed(robot_seed)
    correction = None
    if sim and robot == "realistic":
        from breakfast_cli.calibration_file import load_correction

        correction = load_correction(state.store, int(robot_seed))
    state.setup_options = {"robot": robot, "recovery": bool(recovery), "robot_seed": int(robot_seed),
                           "camera_correction": correction}


def callback(typer_app: typer.Typer, **kwargs):
    """typer_app.callback() with command()'s error handling: for a group that also runs on its
    own (``breakfast surprise`` beside ``breakfast surprise accept``)."""

    class _Callback:  # command() registers through .command(); route that to .callback()
        @staticmethod
        def command(_name, **kw):
            return typer_app.callback(**kw)

    return command(_Callback, None, invoke_without_command=True, **kwargs)
