"""calibration.yaml in the store: the head-camera correction of the household's robot.

    save_calibration(store, robot_seed, correction, procedure, residuals)   # atomic, locked
    load_correction(store, robot_seed) -> dict | None   # for --sim runs of the realistic robot
    check_writable(store)                               # before a long calibration run

One store has one robot: the file holds the calibration of the robot whose seed it names
(`breakfast calibrate --sim --robot-seed N` writes it, replacing any earlier one).  A run of
the realistic robot reads it:
  - no file: the robot runs uncalibrated ("calibrated": false);
  - a file for the same --robot-seed: its correction is used ("calibrated": true);
  - a file for another robot seed, or one that does not parse: a one-line error naming the
    file (and both seeds), exit 2, nothing run and nothing written.
The ideal robot has nothing to calibrate and never reads the file.

    schema_version: 1
    robot_seed: 0
    calibrated_at: 2025-01-01T12:00:00Z
    camera_correction: {translation_m: [x, y, z], rotation_xyzw: [qx, qy, qz, qw]}
    procedure: {poses, corners_found, household, seed}
    residuals: {views_used, reprojection_px_before, reprojection_px_after, pose_spread_mm, pose_spread_deg}

The correction is the true optical frame in the one the robot's model gives
(breakfast_cli.robot.camera_correction).
"""

from __future__ import annotations

import math
import os
from datetime import datetime, timezone
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.base.yamlio import SCHEMA_VERSION, check_keys, check_schema, dump_yaml, parse_yaml

FILE = "calibration.yaml"
MAX_TRANSLATION_M = 0.1  # a head camera off its mount by more than this is not a calibration


def _redo(robot_seed) -> str:
    return f"run `breakfast calibrate --sim --robot-seed {robot_seed}` to calibrate again"


def _numbers(value, n: int) -> list[float] | None:
    if not isinstance(value, list) or len(value) != n:
        return None
    if any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) for v in value):
        return None
    return [float(v) for v in value]


def parse_calibration(text: str, source: str) -> dict:
    """The file's document, checked: robot_seed and a usable camera_correction."""
    doc = check_schema(parse_yaml(text, source), source, "a camera calibration")
    check_keys(doc, source, ("schema_version", "robot_seed", "calibrated_at", "camera_correction", "procedure",
                             "residuals"))
    seed = doc.get("robot_seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 32:
        raise BreakfastError(f"{source}: robot_seed must be an integer from 0 to {2 ** 32 - 1}; {_redo('N')}")
    corr = doc.get("camera_correction")
    t = _numbers(corr.get("translation_m"), 3) if isinstance(corr, dict) else None
    q = _numbers(corr.get("rotation_xyzw"), 4) if isinstance(corr, dict) else None
    if t is None or q is None:
        raise BreakfastError(f"{source}: camera_correction needs translation_m (3 numbers) and rotation_xyzw "
                             f"(4 numbers); {_redo(seed)}")
    if abs(math.sqrt(sum(v * v for v in q)) - 1.0) > 1e-3:
        raise BreakfastError(f"{source}: camera_correction.rotation_xyzw is not a unit quaternion; {_redo(seed)}")
    if math.sqrt(sum(v * v for v in t)) > MAX_TRANSLATION_M:
        raise BreakfastError(f"{source}: camera_correction.translation_m is more than {MAX_TRANSLATION_M} m; "
                             f"{_redo(seed)}")
    return {**doc, "camera_correction": {"translation_m": t, "rotation_xyzw": q}}


def load_correction(store, robot_seed: int) -> dict | None:
    """The stored correction for this robot, None when the store has no calibration."""
    text = store.read_text(FILE)
    if text is None:
        return None
    source = str(store.path(FILE))
    doc = parse_calibration(text, source)
    if doc["robot_seed"] != robot_seed:
        raise BreakfastError(f"{source} is the calibration of robot seed {doc['robot_seed']}, not of --robot-seed "
                             f"{robot_seed}: run `breakfast calibrate --sim --robot-seed {robot_seed}` to calibrate "
                             f"robot {robot_seed} (it replaces the file), or pass --robot-seed {doc['robot_seed']}")
    return doc["camera_correction"]


def check_writable(store) -> None:
    """Fail now, not after the robot's work, when the store could not be written."""
    home = Path(store.home)
    if home.exists():
        if not home.is_dir():
            raise BreakfastError(f"home {home} exists and is not a directory")
        if not os.access(home, os.W_OK | os.X_OK):
            raise BreakfastError(f"home {home} is not writable")
        return
    parent = home.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise BreakfastError(f"cannot create home {home}: {parent} is not a writable directory")


def save_calibration(store, robot_seed: int, correction: dict, procedure: dict, residuals: dict) -> Path:
    doc = {"schema_version": SCHEMA_VERSION, "robot_seed": int(robot_seed),
           "calibrated_at": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
           "camera_correction": {"translation_m": list(correction["translation_m"]),
                                 "rotation_xyzw": list(correction["rotation_xyzw"])},
           "procedure": dict(procedure), "residuals": dict(residuals)}
    with store.locked():
        store.write_text(FILE, dump_yaml(doc))
    return store.path(FILE)
