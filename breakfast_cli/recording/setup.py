"""One setup with or without a recording, and its outcome JSON.

    doc = setup_outcome(lambda observers: run_setup(items, ..., observers=observers),
                        record=Path("run.mcap") | None, labels={"items": "milk,cup", "seed": 0},
                        episode=EpisodeRecorder(...) | None)   # breakfast_cli.world.lerobot_recorder

Without ``record`` or ``episode`` it is ``run(...).to_json()``.  With ``record``, a McapRecorder
watches the run; the scored outcome goes into the file's metadata, the file is renamed into
place, and the outcome gets a "record" key ({path, format, bytes, messages, topics}).  With
``episode`` (--lerobot), a LeRobot episode is staged from the robot's own view, its labels from
the scored outcome, and the outcome gets a "lerobot" key ({frames}); nothing else in it changes.
A run that fails or is interrupted leaves no file under the final name and no staged episode.
"""

from __future__ import annotations

from pathlib import Path


def setup_outcome(run, record: Path | None = None, labels: dict | None = None, episode=None) -> dict:
    if record is None and episode is None:
        return run([]).to_json()
    watchers = []
    rec = None
    if record is not None:
        from breakfast_cli.recording.recorder import McapRecorder

        rec = McapRecorder(Path(record), labels)
        watchers.append(rec)
    if episode is not None:
        watchers.append(episode)
    try:
        doc = run(watchers).to_json()
        if rec is not None:
            doc["record"] = rec.close(doc)
        if episode is not None:
            doc["lerobot"] = episode.close(doc, labels)
    except BaseException:
        for w in watchers:
            w.discard()
        raise
    return doc
