"""The built-in RGB-D detector and the detector loader.

    det = load_detector(None)                          # built-in model from data/perception/
    det = load_detector("darknet:yolo.cfg,yolo.weights,obj.names")   # your own YOLO (cv2.dnn)
    det = load_detector("onnx:yolo.onnx,obj.names")
    detections = det.detect(rgb, depth, intrinsics, pose)

Detections are `perception.detection.Detection`s.
The built-in detector: segments above the table plane (segment.py), colour and shape
features (features.py), a random forest (cv2.ml.RTrees) over them with a "background" class
for what is no catalog object, and the lift to 3D with a per-class offset learned in
training (the visible top surface is not the bounding-box centre).  Segments touching the
image border are not reported: part of the object is outside the frame, so neither its
class nor its position can be trusted; the robot turns its head instead (observe.py).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.resources import DATA_DIR, is_file
from breakfast_cli.perception.detection import NMS_RADIUS, UNKNOWN, Detection, check_image, nms

MODEL_DIR = DATA_DIR / "perception"
META_FILE = "model.json"
FOREST_FILE = "rtrees.yml.gz"
BACKGROUND = "__background__"
MODEL_FORMAT = 2  # 2: print, hue and top-shape features (features.N_FEATURES = 45); format 1 is refused
RETRAIN = "retrain with `breakfast perception train`"
# A segment is taken for a catalog object only if its measured height (the top of its points
# above the table) matches one of that object's catalog extents, standing or lying on a side:
# a 12 cm white canister is no 20 cm milk carton whatever its colours.  The tolerance is far
# above the depth noise at the working range (sigma ~4 mm at 1.5 m, camera.py).
HEIGHT_TOL_M, HEIGHT_TOL_FRAC = 0.025, 0.2
# ... and only if its top surface is no wider than that object's footprint (its diagonal, a
# box at any yaw) plus this: a wide tin is no jar of the same height and print.  Only the
# upper bound: a part hidden behind a neighbour makes a segment narrower, never wider.
WIDTH_TOL_M = 0.025
UNKNOWN_MIN_HEIGHT = 0.03  # m: a segment this tall (not a crumb or a shadow) can be an unknown object
# A segment whose lowest points stand more than this share of its height above the table is
# seen only in part (something in front hides its foot): its "none of mine" says the detector
# cannot tell, not that it is something else (a carton's top above a look-alike in front of it)
HIDDEN_FOOT_SHARE = 0.2


def top_width(seg, whole: bool = False) -> float | None:
    """The widest spread of a segment's top-surface points (`whole`: all its points, what it
    covers of the table) along their principal axes (m), robust to a stray pixel (2nd to
    98th percentile); None with too few points."""
    if len(seg.pts) < 5:
        return None
    top = float(np.percentile(seg.heights, 97))
    xy = seg.pts[:, :2] if whole else seg.pts[seg.heights > top - max(0.01, 0.1 * top), :2]
    if len(xy) < 5:
        return None
    c = xy - xy.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    proj = c @ vt.T
    return float((np.percentile(proj, 98, axis=0) - np.percentile(proj, 2, axis=0)).max())


def base_height(seg) -> float:
    """How high above the table a segment's lowest points are seen (m; 3rd percentile): near
    zero for a thing seen down to the table, more when something in front hides its foot."""
    return float(np.percentile(seg.heights, 3)) if len(seg.heights) else 0.0


def footprint_limit(dims) -> float:
    """The widest a catalog object's top can look from above: a box's diagonal (any yaw), a
    round object's diameter, plus WIDTH_TOL_M."""
    return (math.hypot(dims[0], dims[1]) if dims[0] != dims[1] else dims[0] * 1.05) + WIDTH_TOL_M


def size_fits(dims, top: float | None, width: float | None) -> bool:
    """A thing of measured top height and top width could be a catalog object of extents
    `dims` (standing or lying; None: not measured, no objection)."""
    tall = top is None or any(abs(top - d) <= max(HEIGHT_TOL_M, HEIGHT_TOL_FRAC * d) for d in dims)
    return tall and (width is None or width <= footprint_limit(dims))


def _view_frame(cam_t, pos):
    r = np.array([pos[0] - cam_t[0], pos[1] - cam_t[1]])
    r = r / max(np.linalg.norm(r), 1e-9)
    return r, np.array([-r[1], r[0]])


def to_view_offset(cam_t, lifted, truth) -> np.ndarray:
    """truth - lifted in (radial, lateral, z) of the horizontal view direction."""
    r, l = _view_frame(cam_t, lifted)
    d = np.asarray(truth) - np.asarray(lifted)
    return np.array([d[:2] @ r, d[:2] @ l, d[2]])


def from_view_offset(cam_t, lifted, off) -> np.ndarray:
    r, l = _view_frame(cam_t, lifted)
    xy = np.asarray(lifted[:2]) + off[0] * r + off[1] * l
    return np.array([xy[0], xy[1], lifted[2] + off[2]])


def segment_features(rgb, depth, intr, pose):
    """(SceneCut, feature matrix, lifted positions) of one RGB-D frame."""
    from breakfast_cli.perception.features import gradients
    from breakfast_cli.perception.segment import cut_scene

    cut = cut_scene(depth, intr, pose)
    grads = gradients(rgb) if cut.segments else None
    feats, lifted = features_of(cut.segments, cut, rgb, intr, grads)
    cut.grads = grads
    return cut, feats, lifted


def features_of(segments, cut, rgb, intr, grads):
    """(feature matrix, lifted positions) of these segments of a SceneCut."""
    from breakfast_cli.perception.features import N_FEATURES, features, lift, top_height

    feats = np.zeros((len(segments), N_FEATURES), np.float32)
    lifted = np.zeros((len(segments), 3))
    table_z = -cut.plane[1] / cut.plane[0][2] if cut.plane is not None else 0.0
    for i, seg in enumerate(segments):
        zmed = float(np.median(cut.depth[seg.ys, seg.xs]))
        feats[i] = features(seg, rgb, intr, zmed, grads)
        lifted[i] = lift(seg, table_z, top_height(seg))
    return feats, lifted


class BuiltinDetector:
    """Segments + cv2.ml.RTrees classifier + lifting (see the module docstring)."""

    name = "builtin"

    def __init__(self, forest, classes: list[str], offsets: dict[str, list[float]], meta: dict):
        self.forest = forest
        self.classes = classes
        self.offsets = {k: np.asarray(v, float) for k, v in offsets.items()}
        self.meta = meta
        self.last_ms = 0.0
        # an object cut by the frame edge is not reported (its 3D position would be wrong):
        # the robot looks again with another head pose (observe.py)
        self.keep_truncated = False
        self.sizes: dict[str, float] = {}  # longest footprint side per class (from the catalog)
        self.extents: dict[str, tuple[float, float, float]] = {}  # catalog extents per class
        # open set (detect(..., open_set=True), perception.detection.enable_open_set): segments
        # it takes for none of its objects, or whose size rules out the class it voted for, are
        # reported as UNKNOWN; off by default (teaching wants catalog names only)
        self.report_unknown = False

    def set_catalog(self, catalog) -> None:
        """What the robot knows of its objects' sizes (for merging split segments and the height check)."""
        self.sizes = {o.name: max(o.size[:2]) for o in catalog.objects}
        self.extents = {o.name: tuple(o.size) for o in catalog.objects}

    def height_fits(self, label: str, top: float) -> bool:
        dims = self.extents.get(label)
        return dims is None or any(abs(top - d) <= max(HEIGHT_TOL_M, HEIGHT_TOL_FRAC * d) for d in dims)

    def width_fits(self, label: str, seg) -> bool:
        """The segment's top surface is no wider than the catalog footprint allows (WIDTH_TOL_M)."""
        dims = self.extents.get(label)
        width = top_width(seg)
        return dims is None or width is None or width <= footprint_limit(dims)

    def classify(self, feats: np.ndarray):
        """(class index, score) per row: the forest's majority vote and its share of the trees."""
        if len(feats) == 0:
            return np.zeros(0, int), np.zeros(0)
        import cv2

        votes = self.forest.getVotes(feats.astype(np.float32), cv2.ml.ROW_SAMPLE)
        header = votes[0].astype(int)  # class labels
        counts = votes[1:].astype(np.float64)
        best = np.argmax(counts, axis=1)
        score = counts[np.arange(len(counts)), best] / np.maximum(counts.sum(axis=1), 1)
        return header[best], score

    def _merge_parts(self, label, parts, cut):
        """Segments of one label closer than 0.8 object lengths are one object split by an
        occluder: merge their points and lift again (there is one object of each kind)."""
        from breakfast_cli.perception.features import lift, top_height
        from breakfast_cli.perception.segment import Segment

        radius = max(NMS_RADIUS, 0.8 * self.sizes.get(label, 0.0))
        parts = sorted(parts, key=lambda p: -p[1])
        merged = []
        while parts:
            seed, rest = parts[0], parts[1:]
            group = [seed] + [p for p in rest if math.dist(p[2][:2], seed[2][:2]) < radius]
            parts = [p for p in rest if not any(p is g for g in group)]
            if len(group) == 1:
                merged.append(tuple(seed))
                continue
            segs = [g[0] for g in group]
            x0 = min(sg.box[0] for sg in segs)
            y0 = min(sg.box[1] for sg in segs)
            x1 = max(sg.box[0] + sg.box[2] for sg in segs)
            y1 = max(sg.box[1] + sg.box[3] for sg in segs)
            seg = Segment(np.concatenate([sg.ys for sg in segs]), np.concatenate([sg.xs for sg in segs]),
                          np.concatenate([sg.pts for sg in segs]), np.concatenate([sg.heights for sg in segs]),
                          (x0, y0, x1 - x0, y1 - y0))
            table_z = -cut.plane[1] / cut.plane[0][2]
            merged.append((seg, max(g[1] for g in group), lift(seg, table_z, top_height(seg))))
        return merged

    def _fits(self, k, seg, top: float) -> bool:
        label = self.classes[k]
        return label != BACKGROUND and self.height_fits(label, top) and self.width_fits(label, seg)

    def _split_joined(self, cut, rgb, intr, feats, lifted, idx, score):
        """Pieces none of its objects, too wide for an object of their height: two things whose
        depth joins them (a carton beside a look-alike a finger's width away) are split in two
        (segment.split_in_two), and the halves kept when one of them is one of its objects."""
        from breakfast_cli.perception.segment import split_in_two

        segs, rows, lifts, ks, ss = list(cut.segments), list(feats), list(lifted), list(idx), list(score)
        out = ([], [], [], [], [])
        for seg, f, pos, k, s in zip(segs, rows, lifts, ks, ss):
            parts = None
            if not self._fits(k, seg, float(f[0])) and self._too_wide(seg, float(f[0])):
                parts = split_in_two(seg)
            if parts is not None:
                pf, pl = features_of(parts, cut, rgb, intr, getattr(cut, "grads", None))
                pk, ps = self.classify(pf)
                if any(self._fits(kk, sg, float(ff[0])) for kk, sg, ff in zip(pk, parts, pf)):
                    for item in zip(parts, pf, pl, pk, ps):
                        for bucket, v in zip(out, item):
                            bucket.append(v)
                    continue
            for bucket, v in zip(out, (seg, f, pos, k, s)):
                bucket.append(v)
        n = len(out[0])
        return (out[0], np.asarray(out[1], np.float32).reshape(n, feats.shape[1]), np.asarray(out[2]).reshape(n, 3),
                np.asarray(out[3], int), np.asarray(out[4], float))

    def _too_wide(self, seg, top: float) -> bool:
        """Wider than some catalog object of its height can look (WIDTH_TOL_M included)."""
        limits = [footprint_limit(d) for d in self.extents.values()
                  if any(abs(top - v) <= max(HEIGHT_TOL_M, HEIGHT_TOL_FRAC * v) for v in d)]
        width = top_width(seg, whole=True)
        return bool(limits) and width is not None and width > min(limits)

    def detect(self, rgb, depth, intr, pose, open_set: bool | None = None) -> list[Detection]:
        """Detections of one RGB-D frame; `open_set` (default: `report_unknown`) also reports
        what it takes for none of its objects as UNKNOWN."""
        report_unknown = self.report_unknown if open_set is None else bool(open_set)
        check_image(rgb, depth)
        if depth is None:
            raise BreakfastError("the built-in detector needs a depth image (--depth)")
        t0 = time.perf_counter()
        cut, feats, lifted = segment_features(rgb, depth, intr, pose)
        idx, score = self.classify(feats)
        segments, feats, lifted, idx, score = self._split_joined(cut, rgb, intr, feats, lifted, idx, score)
        dets = []
        groups: dict[str, list] = {}
        for seg, k, s, pos, f in zip(segments, idx, score, lifted, feats):
            label = self.classes[k]
            if seg.truncated and not self.keep_truncated:
                continue
            fits = label != BACKGROUND and self.height_fits(label, float(f[0])) and self.width_fits(label, seg)
            if not fits:  # f[0]: the segment's top height
                if report_unknown and float(f[0]) >= UNKNOWN_MIN_HEIGHT:
                    # none of mine: as sure as the forest's background vote, or (a size that
                    # rules its class out) as sure as its vote for that class.  Its measured
                    # size goes with it (plain attributes, not reported fields): a robot weighs
                    # it only against objects of that size (two things touching read as one)
                    d = Detection(UNKNOWN, float(s), seg.box, tuple(float(v) for v in pos))
                    d.top_height, d.top_width = float(f[0]), top_width(seg, whole=True)
                    d.base_height = base_height(seg)
                    d.partial = d.base_height > HIDDEN_FOOT_SHARE * d.top_height
                    dets.append(d)
                continue
            groups.setdefault(label, []).append([seg, float(s), pos])
        for label, parts in groups.items():
            for seg, s, pos in self._merge_parts(label, parts, cut):
                if label in self.offsets:
                    pos = from_view_offset(pose.t, pos, self.offsets[label])
                d = Detection(label, s, seg.box, tuple(float(v) for v in pos))
                d.base_height = base_height(seg)
                dets.append(d)
        out = nms(dets)
        self.last_ms = (time.perf_counter() - t0) * 1000.0
        return out


def save_model(forest, classes, offsets, meta, model_dir: Path = MODEL_DIR) -> None:
    import os

    import cv2

    from breakfast_cli.base.outputs import os_error

    doc = {"format": MODEL_FORMAT, "classes": classes, "offsets": {k: [round(float(x), 5) for x in v]
                                                                   for k, v in offsets.items()}, **meta}
    tmp = model_dir / (FOREST_FILE + ".tmp.yml.gz")
    tmpj = model_dir / (META_FILE + ".tmp")
    try:  # both files complete under temporary names first, then renamed: never a new forest with old metadata
        model_dir.mkdir(parents=True, exist_ok=True)
        forest.save(str(tmp))
        if not tmp.is_file() or tmp.stat().st_size == 0:
            raise OSError(28, "the forest could not be written (No space left on device?)")
        with open(tmpj, "w", encoding="utf-8") as fh:
            fh.write(json.dumps(doc, indent=1) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, model_dir / FOREST_FILE)
        os.replace(tmpj, model_dir / META_FILE)
    except (OSError, cv2.error) as exc:
        for p in (tmp, tmpj):
            p.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise os_error(model_dir, exc) from None
        raise BreakfastError(f"cannot write the model in {model_dir}: {str(exc).strip().splitlines()[-1][:120]}") from None


def _offset(value) -> np.ndarray:
    """A per-class (radial, lateral, z) lift offset in metres: three finite numbers of at most 1 m."""
    if not isinstance(value, list) or len(value) != 3 or \
            not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and abs(x) <= 1 for x in value):
        raise ValueError
    return np.array(value, dtype=float)


def load_builtin(model_dir: Path | None = None, catalog=None, retrain: str = RETRAIN) -> BuiltinDetector:
    """The built-in detector from ``model_dir`` (default: the shipped model), checked against the
    catalog both ways: a model for other objects would see things that are not there, or never
    see objects of yours.  ``retrain`` is the fix the errors suggest."""
    import cv2

    model_dir = Path(model_dir) if model_dir else MODEL_DIR
    meta_path, forest_path = model_dir / META_FILE, model_dir / FOREST_FILE
    for path in (meta_path, forest_path):
        if not is_file(path):
            raise BreakfastError(f"perception model file {path} is missing: {retrain}")
    from breakfast_cli.base.yamlio import read_json

    try:
        meta = read_json(meta_path)
    except BreakfastError as exc:
        fault = str(exc).removeprefix(f"{meta_path}: ")
        raise BreakfastError(f"perception model file {meta_path} is corrupt ({fault}): {retrain}") from None
    try:
        classes = meta["classes"]
        offsets = meta.get("offsets", {})
        if not isinstance(classes, list) or not classes \
                or not all(isinstance(c, str) for c in classes) or not isinstance(offsets, dict):
            raise ValueError
        offsets = {str(k): _offset(v) for k, v in offsets.items()}
    except (ValueError, KeyError, TypeError, AttributeError):
        raise BreakfastError(f"perception model file {meta_path} is corrupt: {retrain}") from None
    if meta.get("format") != MODEL_FORMAT:
        raise BreakfastError(f"perception model {meta_path} is of format {meta.get('format')!r}, this version "
                             f"reads format {MODEL_FORMAT} (its features changed): {retrain}")
    try:
        from breakfast_cli.perception.features import N_FEATURES

        forest = cv2.ml.RTrees_load(str(forest_path))
        ok = forest is not None and forest.isTrained() and forest.getVarCount() == N_FEATURES
    except cv2.error:
        ok = False
    if not ok:
        raise BreakfastError(f"perception model file {forest_path} is corrupt: {retrain}")
    if catalog is not None:
        unseen = [n for n in catalog.names if n not in classes]
        if unseen:
            raise BreakfastError(
                f"perception model {meta_path} was not trained on {_some(unseen)} of the catalog {catalog.source}: {retrain}")
        unknown = [c for c in classes if c != BACKGROUND and c not in catalog]
        if unknown:
            raise BreakfastError(
                f"perception model {meta_path} knows objects not in the catalog {catalog.source} "
                f"({_some(unknown)}): {retrain}")
    det = BuiltinDetector(forest, classes, offsets, meta)
    if catalog is not None:
        det.set_catalog(catalog)
    return det


def _some(names, n: int = 5) -> str:
    return ", ".join(names[:n]) + (f" and {len(names) - n} more" if len(names) > n else "")


def load_detector(spec: str | None = None, catalog=None, model_dir: Path | None = None, retrain: str = RETRAIN,
                  label_map: str | None = None):
    """A detector from a spec: None/'builtin', 'darknet:CFG,WEIGHTS,NAMES' or 'onnx:MODEL,NAMES';
    ``label_map`` ('coco' or a YAML file, perception/label_map.py) for a YOLO trained on other classes."""
    if label_map is not None and (spec is None or spec == "builtin"):
        raise BreakfastError("--label-map goes with --detector darknet:... or onnx:... "
                             "(the built-in detector knows the catalog's names)")
    if spec is None or spec == "builtin":
        return load_builtin(model_dir, catalog, retrain)
    kind, _, rest = spec.partition(":")
    if kind in ("darknet", "onnx"):
        from breakfast_cli.perception.yolo import load_yolo

        lm = None
        if label_map is not None:
            from breakfast_cli.house.catalog import load_catalog
            from breakfast_cli.perception.label_map import load_label_map

            lm = load_label_map(label_map, catalog if catalog is not None else load_catalog())
        return load_yolo(kind, rest, catalog, lm)
    raise BreakfastError(
        f"unknown --detector '{spec}': use builtin, darknet:CFG,WEIGHTS,NAMES or onnx:MODEL,NAMES")
