"""Append staged episodes to a LeRobot v3.0 dataset directory, all at once or not at all.

    summary = append_episodes(Path("ds"), [stage_1, stage_2])   # in this order, under DIR's lock
    # {"path", "episodes_added", "frames_added", "episodes", "frames", "first_episode_index"}

A stage is what world/lerobot_recorder.py leaves for one setup: head.mp4, head_depth.mp4,
rows.npz (state, action, task_of_row) and episode.json (length, tasks, stats, labels).

Indices, as LeRobot's writer assigns them (lerobot/datasets/dataset_writer.py save_episode and
dataset_metadata.py _save_episode_metadata): episode_index counts on from the dataset's
total_episodes, index (the global frame index) from total_frames, task_index looks a task up in
meta/tasks.parquet and appends new tasks at the end; an episode's rows go into the latest data
file, its frames onto the end of the latest video file of each key (from_timestamp: that file's
duration before it), and a new file starts when the latest would pass data_files_size_in_mb /
video_files_size_in_mb (update_chunk_file_indices: file-000..file-999 in a chunk, then the
next chunk).  meta/stats.json is the aggregate of the episodes' stats (compute_stats.py
aggregate_feature_stats: count-weighted means and quantiles, pooled variances).

All at once: every file that changes is built in DIR/.lerobot-journal first, a COMMIT list is
written, then each file is renamed into place, info.json last.  An interrupted append is undone
(no COMMIT) or finished (COMMIT) by the next append or check, under the same lock, so the
index never names a half-written episode.  The outcome labels (correct, pe/me/ge per object)
go into meta/episodes as ``labels/...`` columns, beside LeRobot's own.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording import lerobot_format as fmt

LOCK = ".lerobot.lock"
JOURNAL = ".lerobot-journal"
COMMIT = "COMMIT"
STAGE_FILES = {fmt.HEAD: "head.mp4", fmt.HEAD_DEPTH: "head_depth.mp4"}
INDEX_FEATURES = ("timestamp", "frame_index", "episode_index", "index", "task_index")


def _lock(root: Path):
    from filelock import FileLock

    return FileLock(str(root / LOCK), timeout=600)


def recover(root: Path) -> None:
    """Finish (COMMIT written) or undo (not) an append that was interrupted."""
    journal = root / JOURNAL
    if not journal.is_dir():
        return
    commit = journal / COMMIT
    if commit.is_file():
        for rel in json.loads(commit.read_text(encoding="utf-8")):
            src = journal / rel
            if src.exists():
                (root / rel).parent.mkdir(parents=True, exist_ok=True)
                os.replace(src, root / rel)
    shutil.rmtree(journal, ignore_errors=True)


def _mb(path: Path) -> float:
    return path.stat().st_size / 1e6 if path.exists() else 0.0


def _next_file(chunk: int, file: int) -> tuple[int, int]:
    """lerobot/datasets/utils.py update_chunk_file_indices."""
    return (chunk + 1, 0) if file + 1 >= fmt.CHUNKS_SIZE else (chunk, file + 1)


class _Dataset:
    """What is on disk before the append, and what it becomes."""

    def __init__(self, root: Path):
        import pandas as pd
        import pyarrow.parquet as pq

        self.root = root
        if (root / fmt.INFO_PATH).is_file():
            self.info = fmt.read_info(root)
            fmt.check_compatible(root, self.info)
        else:
            self.info = fmt.new_info()
        self.tasks: dict[str, int] = {}
        if (root / fmt.TASKS_PATH).is_file():
            frame = pd.read_parquet(root / fmt.TASKS_PATH)
            self.tasks = {str(t): int(i) for t, i in zip(frame.index, frame["task_index"])}
        self.episodes: list[dict] = []
        for p in sorted((root / "meta" / "episodes").glob("chunk-*/file-*.parquet")):
            self.episodes += pq.read_table(p).to_pylist()
        self.episodes.sort(key=lambda e: e["episode_index"])
        self.stats = json.loads((root / fmt.STATS_PATH).read_text(encoding="utf-8")) \
            if (root / fmt.STATS_PATH).is_file() else None
        if len(self.episodes) != self.info["total_episodes"]:
            raise BreakfastError(f"--lerobot {root}: meta/episodes lists {len(self.episodes)} episodes, info.json "
                                 f"{self.info['total_episodes']}; the dataset is inconsistent")


def append_episodes(root: Path, stages: list[Path]) -> dict:
    fmt.require_lerobot()
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    with _lock(root):
        recover(root)
        ds = _Dataset(root)
        first = ds.info["total_episodes"]
        if stages:
            _append(ds, [Path(s) for s in stages])
        info = fmt.read_info(root) if (root / fmt.INFO_PATH).is_file() else ds.info
    return {"path": str(root), "episodes_added": len(stages), "first_episode_index": first,
            "frames_added": info["total_frames"] - ds.info["total_frames"] if stages else 0,
            "episodes": info["total_episodes"], "frames": info["total_frames"]}


def _read_stage(stage: Path) -> tuple[dict, dict]:
    try:
        doc = json.loads((stage / "episode.json").read_text(encoding="utf-8"))
        with np.load(stage / "rows.npz") as z:
            rows = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise BreakfastError(f"--lerobot: staged episode {stage.name} is incomplete ({exc})") from None
    return doc, rows


def _append(ds: _Dataset, stages: list[Path]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    from breakfast_cli.recording.lerobot_video import concatenate

    root, info = ds.root, ds.info
    journal = root / JOURNAL
    journal.mkdir()
    changed: list[str] = []
    last = ds.episodes[-1] if ds.episodes else None
    ep_index, frame_index = info["total_episodes"], info["total_frames"]

    # -- rows, tasks, episode records -------------------------------------------------------------
    data_loc = (last["data/chunk_index"], last["data/file_index"]) if last else (0, 0)
    data_tables: dict[tuple, list] = {}
    records, all_stats = [], []
    video_parts: dict[str, dict[tuple, list]] = {k: {} for k in fmt.VIDEO_KEYS}
    video_loc = {k: ((last[f"videos/{k}/chunk_index"], last[f"videos/{k}/file_index"]),
                     last[f"videos/{k}/to_timestamp"]) if last else ((0, 0), 0.0) for k in fmt.VIDEO_KEYS}
    pending_video_mb = {k: 0.0 for k in fmt.VIDEO_KEYS}
    pending_data_mb = 0.0
    for stage in stages:
        doc, rows = _read_stage(stage)
        n = int(doc["length"])
        task_ids = []
        for task in doc["tasks"]:
            if task not in ds.tasks:
                ds.tasks[task] = len(ds.tasks)
            task_ids.append(ds.tasks[task])
        task_index = np.asarray(task_ids, dtype=np.int64)[rows["task_of_row"]]
        frames = np.arange(n, dtype=np.int64)
        cols = {"observation.state": rows["state"].astype(np.float32), "action": rows["action"].astype(np.float32),
                "timestamp": (frames / fmt.FPS).astype(np.float32), "frame_index": frames,
                "episode_index": np.full(n, ep_index, dtype=np.int64),
                "index": np.arange(frame_index, frame_index + n, dtype=np.int64), "task_index": task_index}
        # a new data file when the latest would pass its size (as LeRobot's _save_episode_data)
        row_mb = (rows["state"].nbytes + rows["action"].nbytes + 40 * n) / 1e6
        if _mb(root / fmt.DATA_PATH.format(chunk_index=data_loc[0], file_index=data_loc[1])) + pending_data_mb \
                + row_mb >= fmt.DATA_FILE_MB:
            data_loc, pending_data_mb = _next_file(*data_loc), 0.0
        pending_data_mb += row_mb
        data_tables.setdefault(data_loc, []).append(cols)
        stats = dict(doc["stats"])
        for key in INDEX_FEATURES:
            stats[key] = _scalar_stats(cols[key])
        all_stats.append(stats)
        rec = {"episode_index": ep_index, "tasks": list(doc["tasks"]), "length": n,
               "data/chunk_index": data_loc[0], "data/file_index": data_loc[1],
               "dataset_from_index": frame_index, "dataset_to_index": frame_index + n}
        for key in fmt.VIDEO_KEYS:
            (loc, elapsed) = video_loc[key]
            part = stage / STAGE_FILES[key]
            part_mb = _mb(part)
            current = root / fmt.VIDEO_PATH.format(video_key=key, chunk_index=loc[0], file_index=loc[1])
            if (current.exists() or pending_video_mb[key]) and \
                    _mb(current) + pending_video_mb[key] + part_mb >= fmt.VIDEO_FILE_MB:
                loc, elapsed, pending_video_mb[key] = _next_file(*loc), 0.0, 0.0
            pending_video_mb[key] += part_mb
            video_parts[key].setdefault(loc, []).append((part, n))
            rec |= {f"videos/{key}/chunk_index": loc[0], f"videos/{key}/file_index": loc[1],
                    f"videos/{key}/from_timestamp": float(elapsed), f"videos/{key}/to_timestamp": float(elapsed + n / fmt.FPS)}
            video_loc[key] = (loc, elapsed + n / fmt.FPS)
        rec |= {"meta/episodes/chunk_index": 0, "meta/episodes/file_index": 0}
        rec |= {f"stats/{feat}/{stat}": value for feat, fs in stats.items() for stat, value in fs.items()}
        rec |= {f"labels/{k}": v for k, v in doc["labels"].items()}
        records.append(rec)
        ep_index += 1
        frame_index += n

    # -- the files, built in the journal -------------------------------------------------------------
    def out(rel: str) -> Path:
        p = journal / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        changed.append(rel)
        return p

    for (chunk, file), parts in data_tables.items():
        rel = fmt.DATA_PATH.format(chunk_index=chunk, file_index=file)
        new = pa.Table.from_pydict(_merge_cols(parts), schema=_data_schema())
        if (root / rel).exists():
            new = pa.concat_tables([pq.read_table(root / rel).cast(_data_schema()), new])
        pq.write_table(new, out(rel))
    for key in fmt.VIDEO_KEYS:
        for (chunk, file), parts in video_parts[key].items():
            rel = fmt.VIDEO_PATH.format(video_key=key, chunk_index=chunk, file_index=file)
            old = root / rel
            paths, counts = [p for p, _ in parts], [n for _, n in parts]
            if old.exists():
                from breakfast_cli.recording.lerobot_video import frame_count

                paths, counts = [old, *paths], [frame_count(old), *counts]
            concatenate(paths, out(rel), counts)
    episodes = ds.episodes + records
    pq.write_table(pa.Table.from_pylist(_jsonable(episodes)), out(fmt.EPISODES_PATH.format(chunk_index=0, file_index=0)))
    _write_tasks(ds.tasks, out(fmt.TASKS_PATH))
    stats = _aggregate([ds.stats, *all_stats] if ds.stats else all_stats)
    out(fmt.STATS_PATH).write_text(json.dumps(stats, indent=2, sort_keys=True), encoding="utf-8")
    info = dict(info)
    info |= {"total_episodes": ep_index, "total_frames": frame_index, "total_tasks": len(ds.tasks),
             "splits": {"train": f"0:{ep_index}"}}
    out(fmt.INFO_PATH).write_text(json.dumps(info, indent=4), encoding="utf-8")

    # -- commit: fsync everything, list it, rename it into place (info.json last) --------------------
    changed.remove(fmt.INFO_PATH)
    changed.append(fmt.INFO_PATH)
    for rel in changed:
        _fsync(journal / rel)
    commit_tmp = journal / (COMMIT + ".tmp")
    commit_tmp.write_text(json.dumps(changed), encoding="utf-8")
    _fsync(commit_tmp)
    os.replace(commit_tmp, journal / COMMIT)
    recover(root)


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _data_schema():
    import pyarrow as pa

    return pa.schema([("observation.state", pa.list_(pa.float32(), len(fmt.STATE_NAMES))),
                      ("action", pa.list_(pa.float32(), len(fmt.ACTION_NAMES))),
                      ("timestamp", pa.float32()), ("frame_index", pa.int64()), ("episode_index", pa.int64()),
                      ("index", pa.int64()), ("task_index", pa.int64())])


def _merge_cols(parts: list[dict]) -> dict:
    out = {}
    for name in _data_schema().names:
        arr = np.concatenate([p[name] for p in parts])
        out[name] = list(arr) if arr.ndim == 2 else arr
    return out


def _write_tasks(tasks: dict[str, int], path: Path) -> None:
    """As LeRobot's io_utils.write_tasks: a pandas frame, the task text as its index named "task"."""
    import pandas as pd

    order = sorted(tasks, key=tasks.get)
    pd.DataFrame({"task_index": [tasks[t] for t in order]}, index=pd.Index(order, name="task")).to_parquet(path)


def _scalar_stats(values: np.ndarray) -> dict:
    """A (1,)-shaped feature's stats (timestamp, the indices), as LeRobot computes them for every
    numeric feature."""
    from breakfast_cli.recording.lerobot_stats import vector_stats

    return vector_stats(np.asarray(values, dtype=np.float64).reshape(-1, 1))


def _jsonable(rows: list[dict]) -> list[dict]:
    return [{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()} for r in rows]


def _aggregate(stats_list: list[dict]) -> dict:
    """lerobot/datasets/compute_stats.py aggregate_stats over every feature."""
    out = {}
    for feat in stats_list[0]:
        items = [s[feat] for s in stats_list if feat in s]
        counts = np.array([np.asarray(s["count"], dtype=np.float64).reshape(-1)[0] for s in items])
        total = counts.sum()
        shape = np.asarray(items[0]["mean"]).shape
        w = counts.reshape((-1,) + (1,) * len(shape))
        means = np.stack([np.asarray(s["mean"], dtype=np.float64) for s in items])
        var = np.stack([np.asarray(s["std"], dtype=np.float64) ** 2 for s in items])
        mean = (means * w).sum(axis=0) / total
        variance = ((var + (means - mean) ** 2) * w).sum(axis=0) / total
        agg = {"min": np.min(np.stack([np.asarray(s["min"]) for s in items]), axis=0),
               "max": np.max(np.stack([np.asarray(s["max"]) for s in items]), axis=0),
               "mean": mean, "std": np.sqrt(variance), "count": np.array([int(total)])}
        for q in [k for k in items[0] if k.startswith("q") and k[1:].isdigit()]:
            agg[q] = (np.stack([np.asarray(s[q], dtype=np.float64) for s in items]) * w).sum(axis=0) / total
        out[feat] = {k: np.asarray(v).tolist() for k, v in agg.items()}
    return out


@contextlib.contextmanager
def staging(root: Path):
    """A hidden directory in DIR where the run's workers stage their episodes (one filesystem with
    DIR, so a worker on a cluster needs DIR on a filesystem the workers share); removed after,
    and DIR too when this run created it and appended nothing."""
    root = Path(root)
    created = not root.exists()
    try:
        root.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".lerobot-staging-", dir=root))
    except OSError as exc:
        raise BreakfastError(f"--lerobot {root}: cannot write it ({exc.strerror or exc})") from None
    try:
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if created and not (root / fmt.INFO_PATH).exists():
            shutil.rmtree(root, ignore_errors=True)


def append_or_fail(root: Path, stages: list[Path]) -> dict:
    """append_episodes with an OSError (a full disk) as one line; the dataset as it was."""
    try:
        return append_episodes(root, stages)
    except OSError as exc:
        with contextlib.suppress(OSError):
            shutil.rmtree(Path(root) / JOURNAL) if not (Path(root) / JOURNAL / COMMIT).exists() else None
        raise BreakfastError(f"--lerobot {root}: cannot write the dataset ({exc.strerror or exc})") from None
