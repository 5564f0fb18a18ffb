"""One setup with or without a recording, and its outcome JSON.

    doc = setup_outcome(lambda observers: run_setup(items, ..., observers=observers),
                        record=Path("run.mcap") | None, labels={"items": "milk,cup", "seed": 0},
                        episode=EpisodeRecorder(...) | None)   # breakfast_cli.world.lerobot_recorder

Without ``record`` or ``episode`` it is ``run(...).to_json()``.  With ``record``, the run is
handed a RecordRequest: whoever holds the world (the world's driver process,
breakfast_cli.world.process, or sessions/episode.py's in-process path) makes a McapRecorder
beside it, the scored outcome goes into the file's metadata, the file is renamed into place, and
the outcome gets a "record" key ({path, format, bytes, messages, topics}).  With ``episode``
(--lerobot), a LeRobot episode is staged from the robot's own view, its labels from the scored
outcome, and the outcome gets a "lerobot" key ({frames}); nothing else in it changes.  A run
that fails or is interrupted leaves no file under the final name and no staged episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class RecordRequest:
    """Record this run into ``path`` (an observer made on the world's side, where the truth is)."""

    path: Path
    labels: dict | None = None

    def __post_init__(self):
        from breakfast_cli.recording.files import require_record

        require_record()  # the extra's absence is one line here, before any world is built


def setup_outcome(run, record: Path | None = None, labels: dict | None = None, episode=None) -> dict:
    if record is None and episode is None:
        return run([]).to_json()
    watchers = []
    if record is not None:
        watchers.append(RecordRequest(Path(record), labels))
    if episode is not None:
        watchers.append(episode)
    try:
        result = run(watchers)
        if getattr(result, "record_error", None):
            from breakfast_cli.base.errors import BreakfastError

            raise BreakfastError(result.record_error)
        doc = result.to_json()
        if record is not None and "record" not in doc:
            raise RuntimeError("the run was handed a RecordRequest and returned no recording")
        if episode is not None:
            doc["lerobot"] = episode.close(doc, labels)
    except BaseException:
        if episode is not None:
            episode.discard()
        raise
    return doc
