"""Experiment 1 for real: the multi-day protocol with the robot laying the table in PyBullet.

One seed is one household history: a fresh temporary store taught the preset, then
``days`` breakfasts, each executed in a freshly built household whose object jitter,
lighting and sensor noise come from (seed, day).  The schedule is computed first and
every (seed, day) setup runs as its own task (experiments/robot_runs.py, orchestration/),
so every setup is reproducible from its seed and day alone.
"""

from __future__ import annotations

from pathlib import Path

from breakfast_cli.sessions.run_options import RunOptions


def day_seed(seed: int, day: int) -> int:
    return seed * 1000 + day


def sim_executor(state, seed: int, captures: Path | None = None, detect=None, options: RunOptions | None = None,
                 video: Path | None = None, record: Path | None = None, observers=(), lerobot: Path | None = None,
                 kind: str = "serve"):
    """An ``execute(items, steps)`` for serving that runs the robot in the household (serve --sim;
    ``options``: how the robot is set up (RunOptions), default the state's; ``video``: film it there;
    ``record``: an MCAP recording of it, breakfast_cli.recording; ``observers``: watch it, as a
    terminal's step line does); ``lerobot``: each setup stages a LeRobot episode in that directory,
    listed in ``execute.staged`` for the caller to append (recording/lerobot_dataset.py)."""
    from breakfast_cli.recording.setup import setup_outcome
    from breakfast_cli.sessions.episode import run_setup

    detect = detect or state.detector().detect  # the store's own model when it has one
    options = state.run_options if options is None else options
    site = state.site()  # the store's site for its household (sessions/app_state.py)

    def execute(items, steps):
        labels = {"items": ",".join(items), "seed": seed, "kind": kind, **options.to_json()}
        episode = None
        if lerobot is not None:
            from breakfast_cli.world.lerobot_recorder import EpisodeRecorder

            stage = Path(lerobot) / f"{kind}-{len(execute.staged) + 1:03d}"
            episode = EpisodeRecorder(stage, items, seed)

        def run(where):
            return lambda more: run_setup(items, seed=seed, catalog=state.catalog, scene=state.scene,
                                          detect=detect, captures=where, video=video,
                                          observers=[*observers, *more], site=site, options=options)

        if captures is None:
            doc = setup_outcome(run(None), record, labels, episode)
            if episode is not None:
                execute.staged.append(episode.stage)
            return doc
        import tempfile

        from breakfast_cli.base.outputs import publish_files

        # the pictures are taken in a scratch directory, then copied one file at a time (atomically) into
        # --captures: a full disk there is one line (ENOSPC), never an empty DIR after libpng's warnings
        with tempfile.TemporaryDirectory(prefix="breakfast-captures-") as tmp:
            doc = setup_outcome(run(Path(tmp)), record, labels, episode)
            publish_files(Path(tmp), captures, "--captures")
        if episode is not None:
            execute.staged.append(episode.stage)
        return doc

    execute.staged = []
    return execute
