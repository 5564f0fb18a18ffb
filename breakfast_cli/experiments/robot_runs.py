"""A robot experiment as a schedule computed first, then independent setup tasks.

What the robot is asked to set up never depends on how a setup went: the STM counts
what was served, not whether it was laid correctly, and surprises are created from
memory alone.  So a run is planned symbolically (the same serve_once / serve_items calls
as a symbolic run, in a temporary store per seed), and every (seed, day) setup, teaching
trial and surprise setup becomes a task that builds its own world (orchestration/).
Assembling the tasks' results in schedule order gives the very documents the old
one-seed-after-another loop gave.

    config = run_config("simulate-days", state, seeds=[0, 1], days=15)
    plan = build_plan(config, state)             # plan.tasks: 30 setup tasks
    results = run_tasks(plan.tasks, engine, quiet=True)   # or orchestration.execute.execute
    runs = protocol_runs(plan, results)          # one list of day documents per seed
"""

from __future__ import annotations

import json
import random
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.experiments.sim_days import day_seed
from breakfast_cli.orchestration.tasks import SETUP, SURPRISE, TEACH, Task, World
from breakfast_cli.sessions.run_options import RunOptions

REPORT_SETUP_PICTURES = 3  # reproduce all's report shows the final table of the first three setups
# CPU seconds a task takes, for the run time a long command states up front: a setup (and a
# surprise's) is 7-10 CPU s in the README's "Speed: one setup" (bench/bench_exp1.py); a teaching
# trial (`teach --sim-place`: one look at the dining table) about 1.5 CPU s
TASK_CPU_SECONDS = {SETUP: 8.0, SURPRISE: 8.0, TEACH: 1.5}


@dataclass(frozen=True)
class RunConfig:
    """Everything a run's results depend on, JSON-able: a shard records it, merge compares it."""

    command: str  # simulate-days | table1 | table2 | table3 | all
    seeds: tuple[int, ...]  # Experiment 1 household histories (none for table3)
    days: int
    stm_every: int
    stm_days: int
    preset: str | None  # as given, for the record; the breakfasts themselves are below
    breakfasts: tuple  # the taught breakfasts, [{"name", "items"}, ...]
    teach_seeds: tuple[int, ...] = ()  # Table I's learning error: one --sim-place trial per breakfast and seed
    surprise_seeds: tuple[int, ...] = ()  # Table III: surprises created and set up per seed
    surprise_count: int = 5
    creativity_seeds: tuple[int, ...] = ()  # reproduce all's simulated creativity experiments
    setup_options: dict = field(default_factory=dict)  # run_setup(items, seed=..., **setup_options)
    report_pictures: bool = False  # capture the pictures reproduce all's report shows
    environment: dict = field(default_factory=dict)  # software versions, catalog and scene digests

    def to_json(self) -> dict:
        return json.loads(json.dumps(asdict(self)))

    @classmethod
    def from_json(cls, doc: dict) -> "RunConfig":
        tuples = {"seeds", "breakfasts", "teach_seeds", "surprise_seeds", "creativity_seeds"}
        return cls(**{k: tuple(v) if k in tuples else v for k, v in doc.items()})


def resolve_memory(state, preset: str | None, use_home_memory: bool) -> tuple[list[dict], bool]:
    """The breakfasts a protocol teaches, and whether they are the store's: the memory of the store
    --home or $BREAKFAST_HOME names when it holds some and no --preset is given, else the preset
    (paper-7 by default)."""
    from breakfast_cli.house.resources import preset_path
    from breakfast_cli.memory.episodic import load_preset

    if use_home_memory and state.home_given and preset is None:
        memory = [b.to_json() for b in state.memory()]
        if memory:
            return memory, True
    return [b.to_json() for b in load_preset(preset_path(preset or "paper-7"), state.catalog)], False


def run_config(command: str, state, seeds, days: int = 15, stm_every: int = 5, stm_days: int = 5,
               preset: str | None = "paper-7", use_home_memory: bool = False, teach_seeds=(), surprise_seeds=(),
               creativity_seeds=(), setup_options: dict | None = None, report_pictures: bool = False) -> RunConfig:
    from breakfast_cli.experiments.days import check_protocol
    from breakfast_cli.memory import stm
    from breakfast_cli.orchestration.environment import household_digests, software_versions

    stm.check_k(stm_days)
    check_protocol(days, stm_every)
    options = dict(setup_options or {})
    try:
        json.dumps(options)
    except TypeError as exc:
        raise BreakfastError(f"setup options must be JSON values ({exc})") from None
    breakfasts, home_memory = resolve_memory(state, preset, use_home_memory)
    return RunConfig(
        command=command, seeds=tuple(seeds), days=days, stm_every=stm_every, stm_days=stm_days,
        preset=None if home_memory else (preset or "paper-7"),
        breakfasts=tuple(breakfasts),
        teach_seeds=tuple(teach_seeds), surprise_seeds=tuple(surprise_seeds),
        creativity_seeds=tuple(creativity_seeds), setup_options=options, report_pictures=report_pictures,
        environment={**software_versions(), **household_digests(state)},
    )


@dataclass
class Plan:
    config: RunConfig
    memory: list  # Breakfast objects
    days: dict[int, list[dict]]  # seed -> the day documents before the robot's outcome
    surprises: dict[int, list[tuple[dict, dict]]]  # seed -> [(served document, the surprise's own fields)]
    tasks: list[Task]


def build_plan(config: RunConfig, state, captures: str | None = None, videos: Path | None = None,
               report_video: Path | None = None, records: Path | None = None, report_record: Path | None = None,
               lerobot: Path | None = None) -> Plan:
    """The schedule and its tasks.  ``captures="all"``: every setup keeps every camera view
    (simulate-days --captures); the report's pictures come from ``config.report_pictures``.
    ``videos``: every setup is filmed into that directory (video_name: seed and day in the
    name); ``report_video``: the report's first setup is filmed into that file.  ``records`` and
    ``report_record`` likewise for MCAP recordings (breakfast_cli.recording).  ``lerobot``: every
    setup and surprise stages a LeRobot episode in that directory (lerobot_stages lists them)."""
    from breakfast_cli.recording.files import record_name

    from breakfast_cli.memory import episodic
    from breakfast_cli.perception.teaching import check_placement

    catalog, scene = state.catalog, state.scene
    memory = [episodic.make_breakfast(b["name"], b["items"], catalog) for b in config.breakfasts]
    model_dir = state.model_dir  # the store's own perception model, when it has one
    state.detector()  # a model that does not fit the catalog fails here, with the fix, not in a worker
    world = World(catalog, scene, str(model_dir) if model_dir else None, site=state.site())
    opts = RunOptions.from_json(config.setup_options)  # the shard's JSON, made a value once
    days = {seed: schedule_days(state, memory, seed, config.days, config.stm_every, config.stm_days)
            for seed in config.seeds}
    tasks = []
    for seed in config.seeds:
        for day, doc in enumerate(days[seed], 1):
            where = f"seed-{seed}/day-{day:02d}"
            film = str(Path(videos).absolute() / video_name(seed, day)) if videos is not None else None
            rec = str(Path(records).absolute() / record_name(seed, day)) if records is not None else None
            tasks.append(Task(SETUP, seed, day, tuple(doc["items"]), day_seed(seed, day), world, opts,
                              captures, where if captures else None, film, rec))
    if config.report_pictures:
        _mark_report_pictures(tasks)
    if report_video is not None:
        _mark_report_video(tasks, Path(report_video))
    if report_record is not None:
        _mark_report_video(tasks, Path(report_record), field="record")
    if lerobot is not None:
        _mark_lerobot(tasks, Path(lerobot), [SETUP])
    for seed in config.teach_seeds:
        for i, b in enumerate(memory):
            check_placement(list(b.items), scene, catalog)  # before any work, not in a worker
            tasks.append(Task(TEACH, seed, i, tuple(b.items), day_seed(seed, 100 + i), world, opts))
    surprises = {}
    for seed in config.surprise_seeds:
        surprises[seed] = schedule_surprises(state, memory, seed, config.surprise_count)
        for i, (served, _) in enumerate(surprises[seed], 1):
            picture = "final" if config.report_pictures else captures
            where = f"surprises/seed-{seed}/surprise-{i}" if config.report_pictures else f"surprise-{i}"
            tasks.append(Task(SURPRISE, seed, i, tuple(served["items"]), day_seed(seed, 500 + i), world, opts,
                              picture, where if picture else None))
    if lerobot is not None:
        _mark_lerobot(tasks, Path(lerobot), [SURPRISE])
    return Plan(config, memory, days, surprises, tasks)


def _mark_lerobot(tasks: list[Task], stage_root: Path, kinds) -> None:
    """Each setup (or surprise) task stages its LeRobot episode under its own name."""
    import dataclasses

    for i, t in enumerate(tasks):
        if t.kind in kinds:
            tasks[i] = dataclasses.replace(t, lerobot=str(stage_root.absolute() / f"{t.kind}-{t.seed}-{t.index:03d}"))


def lerobot_stages(plan: Plan) -> list[Path]:
    """The staged episodes in the plan's order (seed, day; then the surprises): the dataset's
    episode order, the same on any worker count."""
    return [Path(t.lerobot) for t in plan.tasks if t.lerobot]


def task_counts(config: RunConfig) -> dict[str, int]:
    """How many tasks of each kind a config makes (before planning: surprises as asked for)."""
    return {SETUP: len(config.seeds) * config.days, TEACH: len(config.teach_seeds) * len(config.breakfasts),
            SURPRISE: len(config.surprise_seeds) * config.surprise_count}


def expected_cpu_seconds(configs) -> float:
    """The CPU time the configs' tasks take, roughly (TASK_CPU_SECONDS)."""
    return sum(n * TASK_CPU_SECONDS[kind] for c in configs for kind, n in task_counts(c).items())


def _mark_report_pictures(tasks: list[Task]) -> None:
    """The report shows the final table of the first setups in path order (seed-1 < seed-10 < seed-2)."""
    import dataclasses

    setups = [t for t in tasks if t.kind == SETUP]
    path = lambda t: ("experiment1", f"seed-{t.seed}", f"day-{t.index:02d}")  # noqa: E731
    chosen = {t.key for t in sorted(setups, key=path)[:REPORT_SETUP_PICTURES]}
    for i, t in enumerate(tasks):
        if t.key in chosen:
            tasks[i] = dataclasses.replace(t, capture=t.capture or "final", capture_dir="experiment1/" + "/".join(path(t)[1:]))


def video_name(seed: int, day: int, suffix: str = ".gif") -> str:
    return f"seed-{seed}-day-{day:02d}{suffix}"


def _mark_report_video(tasks: list[Task], path: Path, field: str = "video") -> None:
    """reproduce all --video (--record): the setup whose final table the report shows first is
    filmed (recorded)."""
    import dataclasses

    setups = sorted((t for t in tasks if t.kind == SETUP), key=lambda t: (f"seed-{t.seed}", f"day-{t.index:02d}"))
    if setups:
        i = tasks.index(setups[0])
        tasks[i] = dataclasses.replace(tasks[i], **{field: str(path.absolute())})


def schedule_days(state, memory, seed: int, days: int, stm_every: int, k: int) -> list[dict]:
    """One seed's protocol, symbolically: requested days (seeded) and STM days, in a temporary store."""
    from breakfast_cli.memory import episodic
    from breakfast_cli.planning.serving import serve_once

    names = [b.name for b in memory]
    rng = random.Random(seed)
    out = []
    with tempfile.TemporaryDirectory(prefix="breakfast-schedule-") as tmp:
        run_state = state.with_home(Path(tmp))
        episodic.teach(run_state.store, run_state.catalog, list(memory))
        for day in range(1, days + 1):
            requested = None if day % stm_every == 0 else rng.choice(names)
            doc = serve_once(run_state, requested, seed, k).to_json()
            doc.pop("plan")
            out.append(doc)
    return out


def schedule_surprises(state, memory, seed: int, count: int) -> list[tuple[dict, dict]]:
    """Create ``count`` surprises from memory (Table III) and serve each symbolically."""
    from breakfast_cli.creativity import learn_rules, surprise
    from breakfast_cli.memory import episodic
    from breakfast_cli.planning.serving import serve_items

    graph = learn_rules(memory, state.catalog)
    found = surprise(memory, state.catalog, seed=seed, count=count)
    out = []
    with tempfile.TemporaryDirectory(prefix="breakfast-schedule-") as tmp:
        run_state = state.with_home(Path(tmp))
        episodic.teach(run_state.store, run_state.catalog, list(memory))
        for i, s in enumerate(found, 1):
            served = serve_items(run_state, f"surprise-{i}", s.items).to_json()
            out.append((served, {**s.to_json(), "valid": graph.is_valid(s.items)}))
    return out


# -- assembling results, in schedule order ------------------------------------------------

def protocol_runs(plan: Plan, results: dict) -> list[list[dict]]:
    """One list of day documents per seed: the schedule's day with the robot's outcome."""
    return [[{**doc, **results[f"{SETUP}/{seed}/{day}"]["outcome"]} for day, doc in enumerate(plan.days[seed], 1)]
            for seed in plan.config.seeds]


def learning_errors(plan: Plan, results: dict) -> dict[str, int]:
    """Per taught breakfast: in how many seeds' teaching trials perception saw something else."""
    return {b.name: sum(int(results[f"{TEACH}/{seed}/{i}"]["learning_error"]) for seed in plan.config.teach_seeds)
            for i, b in enumerate(plan.memory)}


def surprise_rows(plan: Plan, results: dict, seed: int) -> list[dict]:
    """Table III's executed surprises of one seed, as the robot set them up."""
    return [{**served, **results[f"{SURPRISE}/{seed}/{i}"]["outcome"], **extra}
            for i, (served, extra) in enumerate(plan.surprises[seed], 1)]


def simulate(state, seeds, days: int = 15, stm_every: int = 5, k: int = 5, preset: str = "paper-7",
             workers: int | None = None, scheduler: str | None = None, setup_options: dict | None = None,
             quiet: bool = True) -> list[list[dict]]:
    """Experiment 1's runs, one list of day documents per seed (for benches and scripts)."""
    from breakfast_cli.orchestration.execute import engine_options, execute

    config = run_config("simulate-days", state, seeds, days, stm_every, k, preset, setup_options=setup_options)
    plan, results = execute(lambda: build_plan(config, state), engine_options(scheduler, workers), quiet)
    return protocol_runs(plan, results)
