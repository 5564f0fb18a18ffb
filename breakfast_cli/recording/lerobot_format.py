"""The LeRobot v3.0 dataset format as this project writes it: paths, features, info.json, checks.

    require_lerobot()                 # pyarrow, pandas and PyAV, or the one-line error naming the extra
    check_lerobot_dir(Path("ds"))     # before any simulation: empty, absent or one of ours at our fps
    features()                        # meta/info.json's "features"
    new_info() -> dict                # meta/info.json of an empty dataset

Everything follows LeRobot's own source (huggingface/lerobot v0.6.1):

- src/lerobot/datasets/utils.py: ``INFO_PATH``, ``STATS_PATH``, ``DEFAULT_TASKS_PATH``,
  ``DEFAULT_EPISODES_PATH``, ``DEFAULT_DATA_PATH``, ``DEFAULT_VIDEO_PATH``
  (``chunk-{chunk_index:03d}/file-{file_index:03d}``), and ``DatasetInfo``'s fields (the keys of
  info.json: codebase_version, fps, features, total_episodes/frames/tasks, chunks_size,
  data_files_size_in_mb, video_files_size_in_mb, data_path, video_path, robot_type, splits);
- src/lerobot/datasets/dataset_metadata.py: ``CODEBASE_VERSION = "v3.0"``;
- src/lerobot/utils/constants.py: ``DEFAULT_FEATURES`` (timestamp float32, frame_index,
  episode_index, index, task_index int64, each of shape (1,));
- src/lerobot/utils/feature_utils.py: a camera's shape (height, width, channels) and its names;
- src/lerobot/configs/video.py: ``DepthEncoderConfig`` (HEVC, gray12le, x265 lossless, log
  quantization between depth_min 0.01 m and depth_max 10 m with shift 3.5 m) and
  src/lerobot/datasets/video_utils.py ``get_video_info`` (the ``video.*`` keys, ``is_depth_map``),
  dataset_metadata.py ``depth_keys`` / ``rescale_depth_stats`` (``info.depth_unit``).

Depth goes as a second video key, as LeRobot stores depth since 0.6 (a 12-bit grey HEVC video
its reader dequantizes), rather than as a per-row array in the parquet (a 320x240 array a row).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from breakfast_cli.base.errors import BreakfastError

LEROBOT_MISSING = "--lerobot needs pyarrow, pandas and PyAV: pip install 'breakfast-cli[lerobot]'"

CODEBASE_VERSION = "v3.0"  # lerobot/datasets/dataset_metadata.py
INFO_PATH = "meta/info.json"  # lerobot/datasets/utils.py
STATS_PATH = "meta/stats.json"
TASKS_PATH = "meta/tasks.parquet"
CHUNK_FILE = "chunk-{chunk_index:03d}/file-{file_index:03d}"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE + ".parquet"
DATA_PATH = "data/" + CHUNK_FILE + ".parquet"
VIDEO_PATH = "videos/{video_key}/" + CHUNK_FILE + ".mp4"
CHUNKS_SIZE = 1000  # DEFAULT_CHUNK_SIZE
DATA_FILE_MB = 100  # DEFAULT_DATA_FILE_SIZE_IN_MB (we keep every episode in file-000: see lerobot_dataset.py)
VIDEO_FILE_MB = 200  # DEFAULT_VIDEO_FILE_SIZE_IN_MB

# The rate of every row: the head camera is sampled (and the state, the action) every 1/FPS simulated
# seconds.  A Fetch's head camera streams at up to 30 Hz; 5 Hz keeps a setup's export at a few CPU
# seconds (bench/bench_lerobot.py) while a step of the arm (~1 s) still spans several rows.
FPS = 5
CAMERA_MODE = "qvga"  # 320x240, one of the Fetch head camera's own output modes (body/camera.py)
HEIGHT, WIDTH = 240, 320
ROBOT_TYPE = "fetch"

HEAD = "observation.images.head"
HEAD_DEPTH = "observation.images.head_depth"
VIDEO_KEYS = (HEAD, HEAD_DEPTH)

JOINTS = ("shoulder_pan", "shoulder_lift", "upperarm_roll", "elbow_flex", "forearm_roll", "wrist_flex",
          "wrist_roll", "torso_lift", "head_pan", "head_tilt")  # breakfast_cli.port.fetch ARM + torso + head
STATE_NAMES = [f"{j}.pos" for j in JOINTS] + ["gripper.opening_m", "base.x_m", "base.y_m", "base.yaw_rad"]
ACTION_NAMES = ([f"{j}.target" for j in JOINTS]
                + ["base.linear_mps", "base.angular_radps", "gripper.goal_opening_m", "gripper.max_effort_n"])

# the RGB video (libx264: a codec LeRobot's VALID_VIDEO_CODECS names; "g" 2 and crf 30 as LeRobot's
# VideoEncoderConfig defaults, no B-frames so episodes concatenate packet by packet)
RGB_CODEC, RGB_PIX_FMT, RGB_OPTIONS = "h264", "yuv420p", {"g": "2", "crf": "30", "bf": "0", "threads": "1"}
# the depth video: LeRobot's DepthEncoderConfig (HEVC Main 12, 12-bit grey, x265 lossless), at x265's
# preset ultrafast (LeRobot leaves x265's medium): measured on the head camera's noisy depth, lossless
# gave it back to within 1 mm (the 12-bit codes' own step) at 51 kB and 16 ms a frame; lossy crf 8
# was 20 kB but off by 7 mm median and 30 mm at the 95th percentile, as much as the sensor's own noise
# (world/camera.py depth_noise), and crf 18 worse.  Single-threaded so the bytes are the same anywhere.
DEPTH_CODEC, DEPTH_PIX_FMT = "hevc", "gray12le"
DEPTH_OPTIONS = {"x265-params": "lossless=1:pools=1:frame-threads=1:log-level=error", "preset": "ultrafast",
                 "bf": "0", "g": "2"}
DEPTH_MIN_M, DEPTH_MAX_M, DEPTH_SHIFT_M, DEPTH_USE_LOG = 0.01, 10.0, 3.5, True
DEPTH_QMAX = 4095  # 12 bits


def require_lerobot() -> None:
    """pyarrow (parquet), pandas (tasks.parquet, as LeRobot reads it) and PyAV (the mp4s)."""
    try:
        import av  # noqa: F401
        import pandas  # noqa: F401
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise BreakfastError(LEROBOT_MISSING) from None


def _vector(names: list[str]) -> dict:
    return {"dtype": "float32", "shape": [len(names)], "names": list(names)}


def _video(channels: int, info: dict) -> dict:
    return {"dtype": "video", "shape": [HEIGHT, WIDTH, channels], "names": ["height", "width", "channels"],
            "info": {"video.height": HEIGHT, "video.width": WIDTH, "video.fps": FPS, "video.channels": channels,
                     "has_audio": False, **info}}


def features() -> dict:
    """meta/info.json's "features": ours, then LeRobot's DEFAULT_FEATURES."""
    return {
        "observation.state": _vector(STATE_NAMES),
        "action": _vector(ACTION_NAMES),
        HEAD: _video(3, {"video.codec": RGB_CODEC, "video.pix_fmt": RGB_PIX_FMT, "video.g": 2, "video.crf": 30,
                         "is_depth_map": False}),
        HEAD_DEPTH: _video(1, {"video.codec": DEPTH_CODEC, "video.pix_fmt": DEPTH_PIX_FMT,
                               "video.depth_min": DEPTH_MIN_M, "video.depth_max": DEPTH_MAX_M,
                               "video.shift": DEPTH_SHIFT_M, "video.use_log": DEPTH_USE_LOG,
                               "video.g": 2, "video.preset": "ultrafast",
                               "video.extra_options": {"x265-params": "lossless=1"},
                               "is_depth_map": True, "depth_unit": "mm"}),
        "timestamp": {"dtype": "float32", "shape": [1], "names": None},
        "frame_index": {"dtype": "int64", "shape": [1], "names": None},
        "episode_index": {"dtype": "int64", "shape": [1], "names": None},
        "index": {"dtype": "int64", "shape": [1], "names": None},
        "task_index": {"dtype": "int64", "shape": [1], "names": None},
    }


def new_info() -> dict:
    return {"codebase_version": CODEBASE_VERSION, "robot_type": ROBOT_TYPE, "total_episodes": 0, "total_frames": 0,
            "total_tasks": 0, "chunks_size": CHUNKS_SIZE, "data_files_size_in_mb": DATA_FILE_MB,
            "video_files_size_in_mb": VIDEO_FILE_MB, "fps": FPS, "splits": {}, "data_path": DATA_PATH,
            "video_path": VIDEO_PATH, "features": features()}


def read_info(root: Path, name: str = "--lerobot") -> dict:
    path = Path(root) / INFO_PATH
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise BreakfastError(f"{name} {root}: cannot read {INFO_PATH} ({getattr(exc, 'strerror', None) or exc})") from None
    if not isinstance(doc, dict):
        raise BreakfastError(f"{name} {root}: {INFO_PATH} is not a JSON object")
    return doc


def check_compatible(root: Path, info: dict, name: str = "--lerobot") -> None:
    """An existing dataset we may append to: v3.0, our fps, our features (names, shapes, codecs)."""
    version = info.get("codebase_version")
    if version != CODEBASE_VERSION:
        raise BreakfastError(f"{name} {root}: a LeRobot dataset of codebase_version {version!r}; "
                             f"episodes are appended only to a {CODEBASE_VERSION} dataset")
    if info.get("fps") != FPS:
        raise BreakfastError(f"{name} {root}: its fps is {info.get('fps')!r}, these episodes are at {FPS} fps; "
                             "give another directory")
    theirs, ours = info.get("features"), features()
    if theirs != ours:
        diff = sorted(set(theirs or {}) ^ set(ours)) or sorted(k for k in ours if (theirs or {}).get(k) != ours[k])
        raise BreakfastError(f"{name} {root}: its features differ from these episodes' ({', '.join(diff[:4])}); "
                             "give another directory")
    for key in ("data_path", "video_path"):
        if info.get(key) != new_info()[key]:
            raise BreakfastError(f"{name} {root}: its {key} is {info.get(key)!r}, not {new_info()[key]!r}")


def is_hidden_work(name: str) -> bool:
    """Our own work files at the top of DIR: the lock, the journal, staged episodes."""
    return name in (".lerobot.lock", ".lerobot-journal") or name.startswith(".lerobot-staging")


def check_lerobot_dir(path: Path, name: str = "--lerobot") -> Path:
    """Before any simulation: DIR is absent (its parent writable), empty, or a LeRobot v3.0 dataset
    of ours (same fps and features) that we can write; the extra is installed.  Nothing is written."""
    from breakfast_cli.base.outputs import check_output_dir, check_path_names

    path = Path(path)
    check_path_names(path, name)
    if path.exists() and not path.is_dir():
        raise BreakfastError(f"{name} {path} exists and is not a directory (give a dataset directory)")
    require_lerobot()
    check_output_dir(path, name)  # absent: its nearest parent is writable; present: writable
    if path.is_dir():
        try:
            entries = [e for e in os.listdir(path) if not is_hidden_work(e)]
        except OSError as exc:
            raise BreakfastError(f"{name} {path}: cannot list it ({exc.strerror or exc})") from None
        if entries:
            if not (path / INFO_PATH).is_file():
                raise BreakfastError(f"{name} {path} is not empty and holds no {INFO_PATH}: not a LeRobot dataset "
                                     "(give an empty or new directory, or one written by --lerobot)")
            check_compatible(path, read_info(path, name), name)
            for sub in ("meta", "data", "videos", "meta/episodes"):
                if (path / sub).exists() and not os.access(path / sub, os.W_OK | os.X_OK):
                    raise BreakfastError(f"{name} {path}: cannot write {sub}/ (permission denied)")
    return path
