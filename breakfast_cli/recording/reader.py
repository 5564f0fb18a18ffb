"""What a recording holds, read back with the `mcap` package (not with the writer's code).

    info = recording_info(Path("run.mcap"))
    info["topics"]    # [{"topic", "schema", "encoding", "messages"}], by topic name
    info["messages"], info["start_s"], info["end_s"], info["duration_s"]   # simulated seconds
    info["run"]       # the run's labels (the file's "run" metadata)
    info["outcome"]   # the setup's outcome as `serve --sim --json` prints it, or None
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.outputs import check_path_names
from breakfast_cli.recording.files import require_record

NS = 1e9


def recording_info(path: Path) -> dict:
    require_record()
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    path = Path(path)
    check_path_names(path, "record info")
    if path.is_dir():
        raise BreakfastError(f"{path} is a directory; give a recording (.mcap) file")
    try:
        st = os.stat(path)
    except OSError:
        raise BreakfastError(f"{path}: no such recording") from None
    if not stat.S_ISREG(st.st_mode):  # a FIFO or a device would block or never end
        raise BreakfastError(f"{path}: not a regular file; give a recording (.mcap) file")
    try:
        with open(path, "rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                raise BreakfastError(f"{path}: no summary section (an unfinished recording?)")
            stats = summary.statistics
            counts = stats.channel_message_counts
            topics = []
            for cid, ch in summary.channels.items():
                schema = summary.schemas.get(ch.schema_id)
                topics.append({"topic": ch.topic, "schema": schema.name if schema else None,
                               "encoding": ch.message_encoding, "messages": int(counts.get(cid, 0))})
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    except BreakfastError:
        raise
    except McapError as exc:
        raise BreakfastError(f"{path}: not a readable MCAP file ({exc})") from None
    except Exception as exc:  # noqa: BLE001 - a truncated or foreign file fails in the parser in many ways
        raise BreakfastError(f"{path}: not a readable MCAP file ({type(exc).__name__}: {exc})") from None
    outcome = None
    if "outcome" in metadata:
        try:
            outcome = json.loads(metadata["outcome"]["json"])
        except (KeyError, ValueError):
            raise BreakfastError(f"{path}: its outcome metadata is not valid JSON") from None
    start, end = stats.message_start_time / NS, stats.message_end_time / NS
    return {"path": str(path), "bytes": path.stat().st_size, "messages": int(stats.message_count),
            "topics": sorted(topics, key=lambda t: t["topic"]), "start_s": round(start, 3), "end_s": round(end, 3),
            "duration_s": round(end - start, 3), "run": metadata.get("run", {}), "outcome": outcome}
