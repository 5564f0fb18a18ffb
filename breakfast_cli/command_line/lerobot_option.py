"""--lerobot DIR on the simulating commands: its help, its staging, its report line.

    with lerobot_run(dir) as stage:          # None: no dataset; else the hidden stage in DIR
        ... run setups, each staging an episode under `stage` ...
        summary = lerobot_append(dir, staged)  # the episodes added, in this order, or none

DIR was checked before any simulation (support.check_options, kind "lerobot").
"""

from __future__ import annotations

import contextlib
from pathlib import Path

LEROBOT_HELP = ("With --sim: add each setup to this LeRobot v3.0 dataset directory as an episode (the robot's "
                "own camera, state and commands; outcome labels per episode); needs breakfast-cli[lerobot].")


@contextlib.contextmanager
def lerobot_run(root: Path | None):
    if root is None:
        yield None
        return
    from breakfast_cli.recording.lerobot_dataset import staging

    with staging(Path(root)) as stage:
        yield stage


def lerobot_append(root: Path | None, stages) -> dict | None:
    if root is None:
        return None
    from breakfast_cli.recording.lerobot_dataset import append_or_fail

    return append_or_fail(Path(root), [Path(s) for s in stages])


def lerobot_line(summary: dict) -> str:
    first = summary["first_episode_index"]
    added = summary["episodes_added"]
    which = (f"episode {first}" if added == 1 else f"episodes {first}-{first + added - 1}") if added else "no episode"
    return (f"lerobot: {summary['path']}: {which} added ({summary['frames_added']} frames); "
            f"{summary['episodes']} episodes, {summary['frames']} frames in all")
