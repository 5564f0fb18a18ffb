"""Train the built-in detector on synthetic captures (even seeds) and evaluate it (odd seeds).

    summary = train(world, images=400, seed=0, progress=cb)      # saves to data/perception/
    report = evaluate(world, detector, images=200, seed=0)        # the `perception eval` figures
    report = evaluate(world, detector, 200, 0, protocol="household")   # the household as it stands
    report = evaluate(world, detector, 200, 0, lookalikes="held_out")  # arrangements among look-alikes
                                                                      # of appearances never trained on

Training alternates arrangements (3-8 objects apart, 0-2 clutter primitives; every other
one with 1-3 generated look-alikes, house/lookalikes.py's training half, beside the objects
they resemble) with crowded ones (6-12 objects millimetres apart, up to the edge, among random decoys that the
"background" class learns to reject; synthetic/decoys.py).

Scoring: a detection is a true positive when an unmatched ground-truth object of its label
lies within MATCH_RADIUS (xy) of it, matched greedily by score.  Objects showing fewer than
MIN_VISIBLE_PX pixels (hidden behind others or out of view) or cut by the image border
(which the detector declines to report) are not expected; a detection on one of those
counts neither way.  Their number is reported ("not_scored").  Position error: 3D distance from a true positive's
position to the object's true bounding-box centre.

The confusion matrix ("confusion") is taken with the detector's open set on
(perception.detection.enable_open_set): for every expected thing in view, a catalog object
or (row "unknown") a distractor or look-alike, the label of the best-scoring detection at its
place: a catalog name, "unknown" (none of mine), or "missed".
"""

from __future__ import annotations

import math
import time

import numpy as np

from breakfast_cli.synthetic.dataset import eval_seed, household_capture, make_capture, train_seed
from breakfast_cli.perception.detector import (
    BACKGROUND,
    MODEL_DIR,
    BuiltinDetector,
    save_model,
    segment_features,
    to_view_offset,
)

MATCH_RADIUS = 0.05
MIN_LABEL_SHARE = 0.6  # a training segment takes an object's label when most pixels are its
PROTOCOLS = ("arrangements", "household")


def _label_segments(cut, cap, body_to_name):
    """Training labels from the label mask: the majority body of each segment, or background."""
    labels, truth_pos = [], []
    truth_by_body = {t.body: t for t in cap.truth}
    mask = cap.frame.label_mask
    for seg in cut.segments:
        ids, counts = np.unique(mask[seg.ys, seg.xs], return_counts=True)
        k = int(np.argmax(counts))
        body, share = int(ids[k]), counts[k] / counts.sum()
        if body in truth_by_body and share >= MIN_LABEL_SHARE:
            labels.append(body_to_name[body])
            truth_pos.append(truth_by_body[body].position)
        elif body in truth_by_body:
            labels.append(None)  # a mixed segment: neither object nor background, left out
            truth_pos.append(None)
        else:
            labels.append(BACKGROUND)
            truth_pos.append(None)
    return labels, truth_pos


def collect(world, seeds, clutter: bool, progress=None, crowded_every: int = 0, pool=None,
            lookalikes_every: int = 0, lookalikes=None):
    """Features, labels, lifted and true positions, camera positions over captures
    (every `crowded_every`-th capture a crowded one among decoys from `pool`; of the others,
    every `lookalikes_every`-th one with look-alikes from `lookalikes` beside the objects they
    resemble, synthetic/decoys.lookalike_pool)."""
    body_to_name = {b: n for n, b in world.bodies.items()}
    X, y, lifted, truth, cams = [], [], [], [], []
    for i, s in enumerate(seeds):
        crowded = bool(crowded_every) and i % crowded_every == crowded_every - 1
        alike = (lookalikes if lookalikes is not None and not crowded and lookalikes_every
                 and (i // max(1, crowded_every)) % lookalikes_every == 0 else None)
        cap = make_capture(world, s, clutter=clutter, crowded=crowded, pool=pool, lookalikes=alike)
        f = cap.frame
        cut, feats, lift = segment_features(f.rgb, f.depth, f.intrinsics, f.pose)
        labels, tpos = _label_segments(cut, cap, body_to_name)
        for i, lab in enumerate(labels):
            if lab is None or cut.segments[i].truncated:  # the detector never reports those
                continue
            X.append(feats[i])
            y.append(lab)
            lifted.append(lift[i])
            truth.append(tpos[i])
            cams.append(f.pose.t)
        if progress:
            progress()
    return X, y, lifted, truth, cams


def fit_forest(X, y_idx, seed: int, trees: int = 120):
    import cv2

    cv2.setRNGSeed(seed)
    forest = cv2.ml.RTrees_create()
    forest.setMaxDepth(18)
    forest.setMinSampleCount(2)
    forest.setActiveVarCount(0)
    forest.setCalculateVarImportance(False)
    forest.setTermCriteria((cv2.TERM_CRITERIA_MAX_ITER, trees, 0))
    forest.train(np.asarray(X, np.float32), cv2.ml.ROW_SAMPLE, np.asarray(y_idx, np.int32))
    return forest


def train(world, images: int, seed: int = 0, progress=None, model_dir=MODEL_DIR, save: bool = True) -> dict:
    t0 = time.perf_counter()
    from breakfast_cli.synthetic.decoys import DecoyPool, lookalike_pool

    seeds = [train_seed(seed, i) for i in range(images)]
    pool = DecoyPool(world.client, seed, catalog=world.catalog)  # random decoys and look-alikes (training half)
    # every other plain arrangement has look-alikes (training half) beside what they resemble
    alike = lookalike_pool(world.client, world.catalog, 2 * seed, held_out=False)
    X, y, lifted, truth, cams = collect(world, seeds, clutter=True, progress=progress, crowded_every=2, pool=pool,
                                        lookalikes_every=2, lookalikes=alike)
    classes = list(world.catalog.names) + [BACKGROUND]
    present = sorted(set(y), key=classes.index)
    if len(present) < 2:
        from breakfast_cli.base.errors import BreakfastError

        raise BreakfastError("too few training segments: render more images (--images)")
    y_idx = [classes.index(v) for v in y]
    forest = fit_forest(X, y_idx, seed)
    # per-class lifting offsets: median residual in the view frame
    offsets = {}
    for name in world.catalog.names:
        res = [to_view_offset(c, l, t) for lab, l, t, c in zip(y, lifted, truth, cams) if lab == name]
        if res:
            offsets[name] = np.median(np.asarray(res), axis=0).tolist()
    from collections import Counter

    tally = Counter(y)
    counts = {c: tally[c] for c in classes if tally[c]}
    meta = {"trained_on": {"images": images, "seed": seed, "seeds": "even", "crowded": "every 2nd",
                           "decoy_designs": len(pool),
                           "lookalike_designs": "training half (house/lookalikes.py)",
                           "lookalike_arrangements": "every 2nd plain one", "segments": len(y), "per_class": counts}}
    if save:
        save_model(forest, classes, offsets, meta, model_dir)
    det = BuiltinDetector(forest, classes, offsets, meta)
    det.set_catalog(world.catalog)
    return {"images": images, "segments": len(y), "classes": len(present), "seconds": time.perf_counter() - t0,
            "model_dir": str(model_dir), "detector": det}


def match(dets, truth):
    """Greedy matching -> (tp list of (label, error), false-positive detections, fn labels, hidden)."""
    expected = [t for t in truth if t.expected]
    hidden = [t for t in truth if not t.expected]
    used = set()
    tps, fps = [], []
    for d in sorted(dets, key=lambda d: -d.score):
        if d.position is None:
            fps.append(d)
            continue
        best, best_dist = None, MATCH_RADIUS
        for i, t in enumerate(expected):
            if i in used or t.name != d.label:
                continue
            dist = math.dist(d.position[:2], t.position[:2])
            if dist < best_dist:
                best, best_dist = i, dist
        if best is not None:
            used.add(best)
            tps.append((d.label, math.dist(d.position, expected[best].position)))
        elif any(math.dist(d.position[:2], t.position[:2]) < MATCH_RADIUS for t in hidden):
            continue  # found something we did not expect to be visible: no penalty either way
        else:
            fps.append(d)
    fns = [t.name for i, t in enumerate(expected) if i not in used]
    return tps, fps, fns, len(hidden)


def evaluate(world, detector, images: int, seed: int = 0, progress=None, protocol: str = "arrangements",
             intrinsics=None, lookalikes: str | None = None, appearances: str | None = None) -> dict:
    """Per-class precision/recall and 3D error over held-out captures: random arrangements
    on the household's tables, or (protocol "household") the household as it stands; at
    `intrinsics` (default the 640x480 head camera); `appearances` ("batch" or "brand",
    house/lookalikes.held_out_appearance): the catalog objects in arrangements wear
    appearances never used in training."""
    from breakfast_cli.body.camera import FETCH_HEAD

    from breakfast_cli.perception.detection import UNKNOWN, enable_open_set
    from breakfast_cli.synthetic.decoys import lookalike_pool

    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown evaluation protocol {protocol!r}")
    if lookalikes not in (None, "held_out", "training"):
        raise ValueError(f"unknown look-alike half {lookalikes!r}")
    # the evaluation's look-alikes come from a seed of their own (odd: never a training pool's)
    alike = None if lookalikes is None else lookalike_pool(world.client, world.catalog, 2 * seed + 1,
                                                            held_out=lookalikes == "held_out")
    if appearances is not None and protocol != "arrangements":
        raise ValueError("held-out appearances go with the random arrangements")
    dressing = None
    if appearances is not None:
        from breakfast_cli.synthetic.appearances import AppearancePool

        dressing = AppearancePool(world, appearances, 2 * seed + 1)
    detect, _ = enable_open_set(detector.detect)
    matrix: dict[str, dict[str, int]] = {}
    intrinsics = intrinsics or FETCH_HEAD
    names = world.catalog.names
    tp = {n: 0 for n in names}
    fp = {n: 0 for n in names}
    fn = {n: 0 for n in names}
    errors, det_ms, render_ms, hidden, truncated = [], [], [], 0, 0
    distractors_seen, taken_for = 0, {}  # taken_for: {label: detections on a distractor}
    pairs = {n: set(world.catalog.lookalikes(n)) for n in names}
    confusion: dict[str, int] = {}  # "milk->juice": the milk detected as juice (at its place)
    for i in range(images):
        if protocol == "household":
            cap = household_capture(world, eval_seed(seed, i), labels=False, intrinsics=intrinsics)
        else:
            cap = make_capture(world, eval_seed(seed, i), clutter=False, labels=False, intrinsics=intrinsics,
                               lookalikes=alike, appearances=dressing)
        truncated += sum(1 for t in cap.truth if t.truncated and t.visible_px > 0)
        f = cap.frame
        t0 = time.perf_counter()
        dets = detect(f.rgb, f.depth, f.intrinsics, f.pose)
        det_ms.append((time.perf_counter() - t0) * 1000.0)
        render_ms.append(f.render_ms)
        _confusion(matrix, dets, cap, UNKNOWN)
        dets = [d for d in dets if d.label != UNKNOWN]  # P/R: the catalog labels
        tps, fps, fns, h = match(dets, cap.truth)
        hidden += h
        for lab, err in tps:
            tp[lab] += 1
            errors.append(err)
        for d in fps:
            if d.label in fp:
                fp[d.label] += 1
            if d.position is not None:
                for t in cap.truth:
                    if d.label in pairs.get(t.name, ()) and math.dist(d.position[:2], t.position[:2]) < MATCH_RADIUS:
                        key = f"{t.name}->{d.label}"
                        confusion[key] = confusion.get(key, 0) + 1
            if d.position is not None and any(
                    math.dist(d.position[:2], t.position[:2]) < MATCH_RADIUS for t in cap.distractors):
                taken_for[d.label] = taken_for.get(d.label, 0) + 1  # a distractor taken for this object
        distractors_seen += sum(1 for t in cap.distractors if t.expected)
        for lab in fns:
            fn[lab] += 1
        if progress:
            progress()
    classes = {}
    for n in names:
        support = tp[n] + fn[n]
        if support == 0 and fp[n] == 0:
            continue
        classes[n] = {
            "precision": round(tp[n] / (tp[n] + fp[n]), 4) if tp[n] + fp[n] else 0.0,
            "recall": round(tp[n] / support, 4) if support else 0.0,
            "support": support,
        }
    err = np.asarray(errors) if errors else np.asarray([float("nan")])
    return {
        "images": images,
        "classes": classes,
        "position_error_m": {"median": round(float(np.median(err)), 5), "p95": round(float(np.percentile(err, 95)), 5)},
        "ms_per_frame": round(float(np.mean(det_ms)), 2) if det_ms else 0.0,
        "render_ms_per_frame": round(float(np.mean(render_ms)), 2) if render_ms else 0.0,
        "not_scored": {"hidden_or_truncated": hidden, "truncated_by_frame": truncated},
        "match_radius_m": MATCH_RADIUS,
        "protocol": protocol,
        # look-alikes taken for one another: true object -> label detected at its place
        "lookalike_confusion": {f"{a}->{b}": confusion.get(f"{a}->{b}", 0)
                                for a in names for b in sorted(pairs[a])},
        "distractors": {"seen": distractors_seen, "taken_for_objects": sum(taken_for.values()),
                        "as": dict(sorted(taken_for.items()))},
        # true thing (a catalog name, or "unknown": a distractor or look-alike) -> what was detected there
        "confusion": {k: dict(sorted(v.items())) for k, v in sorted(matrix.items())},
        "lookalikes": lookalikes,
        "appearances": appearances or "catalog",  # the catalog objects' own, or a held-out kind
    }


def _confusion(matrix: dict, dets, cap, unknown: str) -> None:
    """Add one capture's expected things to the confusion matrix: the best-scoring detection
    (any label) within MATCH_RADIUS of each, or "missed"."""
    for t, row in [(t, t.name) for t in cap.truth] + [(t, unknown) for t in cap.distractors]:
        if not t.expected:
            continue
        near = [d for d in dets if d.position is not None and math.dist(d.position[:2], t.position[:2]) < MATCH_RADIUS]
        got = max(near, key=lambda d: d.score).label if near else "missed"
        matrix.setdefault(row, {})
        matrix[row][got] = matrix[row].get(got, 0) + 1
