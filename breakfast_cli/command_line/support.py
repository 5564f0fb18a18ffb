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
  directory, not a device, FIFO or socket (but /dev/null, which discards: base/outputs.py), its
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
import sys
from pathlib import Path

import typer

from breakfast_cli.base.errors import BreakfastError, TasksFailed
from breakfast_cli.base.outputs import check_output_dir, check_output_file
from breakfast_cli.sessions.app_state import ROBOTS, AppState, check_robot_seed



def get_state(ctx: typer.Context) -> AppState:
    root = ctx.find_root()
    if not isinstance(root.obj, AppState):
        root.obj = AppState()
    return root.obj


def fail(message: str) -> None:
    """Print a one-line error and exit 2."""
    from breakfast_cli.base.text import one_line

    typer.echo(f"error: {one_line(message)}", err=True)
    raise typer.Exit(2)


def command(app: typer.Typer, name: str | None = None, outputs: dict[str, str] | None = None, **kwargs):
    """app.command() that checks every option first (OPTION_BOUNDS by parameter name, the
    ``outputs`` paths as "dir" or "file") and turns a BreakfastError into one line on stderr
    and exit 2."""

    def decorate(fn):
        arguments = _keep_empty_paths(fn)

        @functools.wraps(fn)
        def wrapper(*args, **kw):
            try:
                check_empty_paths(kw, arguments)
                check_options(kw, outputs or {})
                return fn(*args, **kw)
            except BreakfastError as exc:
                fail(str(exc))
            except TasksFailed as exc:
                for line in exc.lines:
                    typer.echo(f"  {line}", err=True)
                typer.echo(f"error: {exc}", err=True)
                raise typer.Exit(exc.exit_code) from None
            except KeyboardInterrupt as exc:  # Ctrl-C or SIGTERM: work unwound (temporaries removed)
                code = getattr(exc, "exit_code", 130)
                typer.echo("terminated" if code == 143 else "interrupted", err=True)
                raise typer.Exit(code) from None
            except OSError as exc:  # the last net: a file fault no check above foresaw is one line, not a traceback
                where = f"{exc.filename}: " if exc.filename else ""
                fail(f"{where}{exc.strerror or type(exc).__name__}")

        return app.command(name, **kwargs)(wrapper)

    return decorate


class EmptyPath(type(Path())):
    """What an empty path argument becomes: Path("") is ".", so `--out ''` meant the current
    directory (`reproduce merge --out ''` wrote ./results.json); kept apart to be refused by name."""


def _non_empty_path_type(info):
    from typer.models import TyperPath

    class NonEmptyPath(TyperPath):
        def convert(self, value, param, ctx):
            if isinstance(value, str) and value == "":
                return EmptyPath(".")
            return super().convert(value, param, ctx)

    return NonEmptyPath(exists=info.exists, file_okay=info.file_okay, dir_okay=info.dir_okay, writable=info.writable,
                        readable=info.readable, resolve_path=info.resolve_path, allow_dash=info.allow_dash,
                        path_type=info.path_type)


def _keep_empty_paths(fn) -> set[str]:
    """Give every Path option and argument of ``fn`` a type that keeps '' apart; the names of the
    positional arguments among them (their message names no flag)."""
    import inspect

    from typer.models import ArgumentInfo, OptionInfo

    arguments = set()
    for name, param in inspect.signature(fn).parameters.items():
        info = param.default
        if not isinstance(info, (OptionInfo, ArgumentInfo)) or "Path" not in str(param.annotation):
            continue
        if info.click_type is None and info.parser is None:
            info.click_type = _non_empty_path_type(info)
        if isinstance(info, ArgumentInfo):
            arguments.add(name)
    return arguments


def check_empty_paths(values: dict, arguments: set[str]) -> None:
    for param, value in values.items():
        if isinstance(value, EmptyPath) or (isinstance(value, (list, tuple)) and any(isinstance(v, EmptyPath)
                                                                                    for v in value)):
            what = param.upper() if param in arguments else _flag(param)
            raise BreakfastError(f"{what} must not be empty (give a path; '.' for the current directory)")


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


class _Quiet:
    """sim_status when nothing is shown: no observer, no output."""

    observers: tuple = ()

    def update(self, text: str) -> None:
        pass


class _StepLine:
    """A spinner on stderr with the robot's current step ("pick milk"): an observer of the run
    (sessions/episode.py), fed the narration the executor publishes; it feeds nothing back."""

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


from breakfast_cli.base.limits import (  # noqa: E402  (re-exported: commands import the caps from here)
    MAX_COUNT, MAX_DAYS, MAX_IMAGES, MAX_JITTER, MAX_SAMPLES, MAX_SEED, MAX_SEEDS, MAX_SIM_SEEDS, MAX_VIEWS,
    MAX_WORKERS,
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
        if kind in ("video", "video-dir"):  # breakfast_cli.recording.video: a known format, .mp4's extra installed
            from breakfast_cli.recording.video import check_video_dir, check_video_file

            (check_video_file if kind == "video" else check_video_dir)(Path(values[param]), _flag(param))
        elif kind in ("record", "record-dir"):  # breakfast_cli.recording: .mcap, the [record] extra installed
            from breakfast_cli.recording.files import check_record_target

            check_record_target(Path(values[param]), kind, _flag(param))
        elif kind == "lerobot":  # breakfast_cli.recording.lerobot_format: empty, new or one of ours; the extra
            from breakfast_cli.recording.lerobot_format import check_lerobot_dir

            check_lerobot_dir(Path(values[param]), _flag(param))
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
    from breakfast_cli.base.errors import twice

    doubled = twice(seeds)
    if doubled:
        raise BreakfastError(f"{name}: seed {doubled[0]} is listed twice")
    return seeds



# The simulated robot's options, shared by every --sim command and the robot tables.
from breakfast_cli.command_line import completion  # noqa: E402  (light: the completers import what they read lazily)

ROBOT_OPTION = typer.Option("realistic", "--robot", autocompletion=completion.choices(ROBOTS), help="realistic (estimates its own pose; a per-robot camera "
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
    flag = sim_output_flag(captures, video, record)
    if ros and flag:
        raise BreakfastError(f"{flag} needs --sim (over ROS, record with rosbag)")


def sim_output_flag(captures=None, video=None, record=None) -> str | None:
    """The first of --captures, --video, --record that was given (each needs --sim), or None."""
    given = {"--captures": captures, "--video": video, "--record": record}
    return next((flag for flag, value in given.items() if value is not None), None)


RECOVERY_OPTION = typer.Option(True, "--recovery/--no-recovery", help="Retry (after a fresh look) an empty pick, "
                               "a drop or a bad set-down.")
ROBOT_SEED_OPTION = typer.Option(0, "--robot-seed", help="Which realistic robot (its calibration flaws are drawn "
                                 "from this, like a serial number).")



def callback(typer_app: typer.Typer, **kwargs):
    """typer_app.callback() with command()'s error handling: for a group that also runs on its
    own (``breakfast surprise`` beside ``breakfast surprise accept``)."""

    class _Callback:  # command() registers through .command(); route that to .callback()
        @staticmethod
        def command(_name, **kw):
            return typer_app.callback(**kw)

    return command(_Callback, None, invoke_without_command=True, **kwargs)
