"""Teaching from what the robot sees: `teach --image` here, and the checks `teach --sim-place` shares.

    seen = see_image(Path("rgb.png"), Path("depth.npy"), catalog)       # list of labels
    items = check_placement(["milk", "cup"], scene, catalog)            # before any simulation

For `--sim-place` (breakfast_cli.sessions.teaching) the user "places" the objects on the dining
slots in the simulated household (physics settles them), the robot stands at the dining
table's approach and looks with its own head camera (a head sweep), and perception reports
what it detected, from the camera pose the robot believes.  What was seen, not what was placed,
is what gets taught; a difference between the two is the paper's learning error (LE).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError



def unique_in_catalog_order(labels, catalog) -> list[str]:
    return sorted(set(labels), key=catalog.index)


def check_placement(items: list[str], scene, catalog) -> list[str]:
    """Validate a --sim-place list before any simulation: known, none twice, fits the slots."""
    canon = list(catalog.canonical(items))
    slots = len(scene.dining.slots)
    if len(canon) > slots:
        raise BreakfastError(f"{len(canon)} objects do not fit the dining table's {slots} place slots")
    return canon



def read_rgb(path: Path) -> np.ndarray:
    import cv2

    from breakfast_cli.perception.image_io import decode_image

    img = decode_image(Path(path), cv2.IMREAD_COLOR, "--image")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def read_depth(path: Path, shape) -> np.ndarray:
    """Depth in metres from a .npy (metres) or a 16-bit PNG (millimetres)."""
    import cv2

    from breakfast_cli.perception.image_io import decode_image, load_npy

    path = Path(path)
    if path.suffix.lower() == ".npy":
        depth = load_npy(path, "--depth")
    else:
        raw = decode_image(path, cv2.IMREAD_UNCHANGED, "--depth")
        if raw.ndim != 2 or raw.dtype != np.uint16:
            raise BreakfastError(f"--depth {path} must be a single-channel 16-bit PNG of millimetres")
        depth = raw.astype(np.float32) / 1000.0
    if depth.shape != tuple(shape):
        raise BreakfastError(f"--depth {path} is {depth.shape[1]}x{depth.shape[0]} but the image is "
                             f"{shape[1]}x{shape[0]}: they must be the same size")
    depth = np.where(np.isfinite(depth) & (depth > 0), depth, 0).astype(np.float32)
    return depth


def default_teach_pose(scene):
    """The camera pose the robot teaches from: the dining table's approach, torso up, head at the centre."""
    from breakfast_cli.body.camera import head_camera_pose, look_at
    from breakfast_cli.perception.observe import TORSO

    t = scene.dining
    return head_camera_pose(t.approach, *look_at(t.approach, (*t.center, t.size[2]), TORSO), TORSO)


def see_image(rgb_path: Path, depth_path: Path | None, scene, catalog, detector_spec=None, camera_json=None):
    """Labels seen in an image file (with depth for the built-in detector)."""
    from breakfast_cli.body.camera import FETCH_HEAD, Intrinsics
    from breakfast_cli.perception.detector import load_detector

    # a loaded detector, or a spec; a missing model fails before the image is read
    det = detector_spec if hasattr(detector_spec, "detect") else load_detector(detector_spec, catalog)
    rgb = read_rgb(rgb_path)
    depth = read_depth(depth_path, rgb.shape[:2]) if depth_path is not None else None
    if depth is None and getattr(det, "name", "") == "builtin":
        raise BreakfastError("the built-in detector needs --depth (or use --detector darknet:CFG,WEIGHTS,NAMES)")
    pose, intr = default_teach_pose(scene), FETCH_HEAD
    if camera_json is not None:
        pose, intr = _camera_from_json(camera_json, rgb.shape)
    elif rgb.shape[:2] != (FETCH_HEAD.height, FETCH_HEAD.width):
        intr = Intrinsics(rgb.shape[1], rgb.shape[0], FETCH_HEAD.fx * rgb.shape[1] / FETCH_HEAD.width,
                          FETCH_HEAD.fy * rgb.shape[0] / FETCH_HEAD.height)
    dets = det.detect(rgb, depth, intr, pose)
    return unique_in_catalog_order([d.label for d in dets], catalog), dets


def _camera_from_json(path: Path, shape):
    """Intrinsics and pose from a camera file (a detections.json from `breakfast capture`), checked:
    positive finite intrinsics, a rotation matrix and a finite position."""
    from breakfast_cli.base.yamlio import read_json
    from breakfast_cli.body.camera import CameraPose, Intrinsics

    doc = read_json(path)
    bad = BreakfastError(f"--camera {path}: not a camera file (detections.json from `breakfast capture`)")
    try:
        views = doc.get("views") if isinstance(doc, dict) and "views" in doc else [doc]
        view = views[0]
        i = view["intrinsics"]
        width, height = i["width"], i["height"]
        if not all(isinstance(v, int) and not isinstance(v, bool) and 0 < v <= 16384 for v in (width, height)):
            raise ValueError
        fx, fy = float(i["fx"]), float(i["fy"])
        if not all(np.isfinite(v) and 0 < v < 1e6 for v in (fx, fy)):
            raise ValueError
        intr = Intrinsics(width, height, fx, fy)
        raw = view["camera_pose"]
        r = np.asarray(raw["R"], float).reshape(3, 3)
        t = np.asarray(raw["t"], float).reshape(3)
        if not (np.isfinite(r).all() and np.isfinite(t).all() and np.abs(t).max() < 1e4
                and np.allclose(r @ r.T, np.eye(3), atol=1e-3)):
            raise ValueError
        pose = CameraPose.from_dict(raw)
    except (ValueError, KeyError, TypeError, IndexError, AttributeError):
        raise bad from None
    if (intr.height, intr.width) != tuple(shape[:2]):
        raise BreakfastError(f"--camera {path} is for {intr.width}x{intr.height} images, the image is {shape[1]}x{shape[0]}")
    return pose, intr
