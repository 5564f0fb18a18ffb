"""One episode staged on disk before it joins a dataset (recording/lerobot_dataset.py appends it).

    stage = StagedEpisode(Path("DIR/.lerobot-staging-x/setup-001"))
    stage.add(rgb, depth_mm, state, action, task)      # one row; its frames go straight into the mp4s
    stage.write(labels)                                # rows.npz and episode.json (the last file: the
                                                       # stage is complete only with it)
    stage.abort()                                      # instead: nothing left

Its files: head.mp4 and head_depth.mp4 (recording/lerobot_video.py), rows.npz (state, action,
task_of_row) and episode.json (length, tasks in order of first use, LeRobot's episode stats,
the outcome labels).
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from breakfast_cli.recording import lerobot_format as fmt
from breakfast_cli.recording.lerobot_stats import ImageStats, vector_stats


class StagedEpisode:
    def __init__(self, where: Path):
        from breakfast_cli.recording.lerobot_video import EpisodeVideo

        self.where = Path(where)
        self.where.mkdir(parents=True, exist_ok=True)
        self._videos = [EpisodeVideo(self.where / "head.mp4", depth=False),
                        EpisodeVideo(self.where / "head_depth.mp4", depth=True)]
        self._rgb_stats, self._depth_stats = ImageStats(3, 256, 1 / 255), ImageStats(1, 65536, 1.0)
        self._state: list[np.ndarray] = []
        self._action: list[np.ndarray] = []
        self._task_of_row: list[int] = []
        self.tasks: list[str] = []
        self._closed = False

    @property
    def rows(self) -> int:
        return len(self._state)

    def add(self, rgb: np.ndarray, depth_mm: np.ndarray, state: np.ndarray, action: np.ndarray, task: str,
            repeat: int = 1) -> None:
        if task not in self.tasks:
            self.tasks.append(task)
        for _ in range(repeat):
            self._videos[0].add(rgb)
            self._videos[1].add(depth_mm)
            self._rgb_stats.add(rgb)
            self._depth_stats.add(depth_mm)
            self._state.append(state)
            self._action.append(action)
            self._task_of_row.append(self.tasks.index(task))

    def close_videos(self) -> None:
        if not self._closed:
            self._closed = True
            for v in self._videos:
                v.close()

    def write(self, labels: dict) -> None:
        self.close_videos()
        state, action = np.stack(self._state), np.stack(self._action)
        np.savez(self.where / "rows.npz", state=state, action=action,
                 task_of_row=np.asarray(self._task_of_row, dtype=np.int64))
        stats = {"observation.state": vector_stats(state), "action": vector_stats(action),
                 fmt.HEAD: self._rgb_stats.stats(), fmt.HEAD_DEPTH: self._depth_stats.stats()}
        doc = {"length": self.rows, "tasks": self.tasks, "stats": stats, "labels": labels}
        tmp = self.where / "episode.json.tmp"
        tmp.write_text(json.dumps(doc, sort_keys=True), encoding="utf-8")
        tmp.replace(self.where / "episode.json")

    def abort(self) -> None:
        for v in self._videos:
            v.abort()
        shutil.rmtree(self.where, ignore_errors=True)


def episode_labels(outcome: dict, labels: dict, image_source: str) -> dict:
    """The episode's outcome labels (scored from the truth after the run; never an observation),
    and where its pictures come from ("head camera at fps" live, "robot's frames, held" from a
    recording)."""
    objects = outcome.get("objects") or []
    robot = outcome.get("robot") or {}
    return {
        "correct": bool(outcome.get("correct")),
        "items": [str(o.get("item")) for o in objects],
        "delivered": [bool(o.get("delivered")) for o in objects],
        "pe": [bool(o.get("pe")) for o in objects],
        "me": [bool(o.get("me")) for o in objects],
        "ge": [bool(o.get("ge")) for o in objects],
        "user_fetch": [bool(o.get("user_fetch")) for o in objects],
        "pose_error_m": [None if o.get("pose_error_m") is None else float(o["pose_error_m"]) for o in objects],
        "seed": int(labels.get("seed", 0)),
        "day": int(labels.get("day", 0)),
        "kind": str(labels.get("kind", "serve")),
        "world_seed": int(labels.get("world_seed", labels.get("seed", 0))),
        "robot": str(robot.get("kind", "")),
        "household": str(robot.get("household", "")),
        "image_source": image_source,
    }
