"""Look at a whole table from where the robot stands, in a few head poses, and fuse what is seen.

    views = table_views(table)                 # [(base_pose, pan, tilt, torso)] from its approach
    objects = fuse([detections of view 1, detections of view 2, ...])   # one Detection per object

(`breakfast capture` renders such a sweep from the world: breakfast_cli.synthetic.capture.)

The paper's robot moved its head until it found what it looked for; here the head sweeps a
table in a few head poses (table_views) from the table's approach pose, torso up, and detections from
all views within FUSE_RADIUS of each other are one object whose label is the one with the
highest summed score.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from breakfast_cli.body.camera import Frame, look_at
from breakfast_cli.perception.detection import Detection

FUSE_RADIUS = 0.05
TORSO = 0.35
SWEEP_REACH = 0.62  # the sweep's outer look points, as a fraction of the table's half length


@dataclass
class Observation:
    table: str
    objects: list[Detection]
    views: list[tuple[Frame, list[Detection]]]


def sweep_points(table, n_views: int = 3) -> list[tuple[float, float, float]]:
    """The points on a table's top a head sweep looks at, spread along its long (local y) axis."""
    reach = table.size[1] / 2 * SWEEP_REACH
    ys = np.linspace(-reach, reach, n_views) if n_views > 1 else np.zeros(1)
    return [(*table.to_world((0.0, float(ly))), table.size[2]) for ly in ys]


def table_views(table, n_views: int = 3, torso: float = TORSO):
    """Head poses (base_pose, pan, tilt, torso) sweeping a table from its approach pose."""
    base = table.approach
    return [(base, *look_at(base, pt, torso), torso) for pt in sweep_points(table, n_views)]


def fuse(per_view: list[list[Detection]]) -> list[Detection]:
    clusters: list[list[Detection]] = []
    for dets in per_view:
        for d in dets:
            if d.position is None:
                continue
            for c in clusters:
                centre = np.mean([e.position[:2] for e in c], axis=0)
                if math.dist(centre, d.position[:2]) < FUSE_RADIUS:
                    c.append(d)
                    break
            else:
                clusters.append([d])
    fused = []
    for c in clusters:
        totals: dict[str, float] = {}
        for d in c:
            totals[d.label] = totals.get(d.label, 0.0) + d.score
        label = max(totals, key=totals.get)
        same = [d for d in c if d.label == label]
        pos = tuple(float(v) for v in np.mean([d.position for d in same], axis=0))
        best = max(same, key=lambda d: d.score)
        fused.append(Detection(label, totals[label] / len(c), best.box, pos))
    return fused



def annotate(rgb: np.ndarray, dets: list[Detection]) -> np.ndarray:
    """The RGB image with boxes and labels drawn (BGR out, for cv2.imwrite)."""
    import cv2

    img = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    for d in dets:
        x, y, w, h = d.box
        cv2.rectangle(img, (x, y), (x + w, y + h), (0, 255, 0), 2)
        text = f"{d.label} {d.score:.2f}"
        (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.45, 1)
        ty = max(y, th + 4)
        cv2.rectangle(img, (x, ty - th - 4), (x + tw + 4, ty), (0, 255, 0), -1)
        cv2.putText(img, text, (x + 2, ty - 3), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return img
