"""One setup with or without a recording, and its outcome JSON.

    doc = setup_outcome(lambda observers: run_setup(items, ..., observers=observers),
                        record=Path("run.mcap") | None, labels={"items": "milk,cup", "seed": 0})

Without ``record`` it is ``run(...).to_json()``.  With it, a McapRecorder watches the run; the
scored outcome goes into the file's metadata, the file is renamed into place, and the outcome
gets a "record" key ({path, format, bytes, messages, topics}); nothing else in it changes.
A run that fails or is interrupted leaves no file under the final name.
"""

from __future__ import annotations

from pathlib import Path


def setup_outcome(run, record: Path | None = None, labels: dict | None = None) -> dict:
    if record is None:
        return run([]).to_json()
    from breakfast_cli.recording.recorder import McapRecorder

    rec = McapRecorder(Path(record), labels)
    try:
        doc = run([rec]).to_json()
        doc["record"] = rec.close(doc)
    except BaseException:
        rec.discard()
        raise
    return doc
