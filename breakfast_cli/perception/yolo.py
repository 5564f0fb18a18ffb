"""A user's own YOLO model through OpenCV's dnn module (the paper used YOLOv2).

    det = load_yolo("darknet", "yolo.cfg,yolo.weights,obj.names", catalog)
    det = load_yolo("onnx", "yolo.onnx,obj.names[,SIZE]", catalog)
    det.detect(rgb, depth=None, intr=None, pose=None) -> list[Detection]

Darknet [region] (YOLOv2) and [yolo] (v3/v4) outputs come out of cv2.dnn as rows of
(cx, cy, w, h, objectness, class scores...) normalised to the image; ONNX exports of
YOLOv5 (1 x N x 5+C) and YOLOv8 (1 x 4+C x N, no objectness, pixels of the input size)
are recognised by shape.  Boxes are lifted to 3D when a depth image and a camera pose are
given: the object segment (segment.py) that fills most of the box, else the median depth
of the box's centre.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.house.resources import is_file
from breakfast_cli.perception.detection import Detection, check_image, nms

CONF_THRESHOLD = 0.4
NMS_IOU = 0.45


def _read_names(path: Path, catalog, label_map=None) -> list[str]:
    """The names file's classes; without a label map every one must be a catalog object."""
    from breakfast_cli.base.yamlio import read_text

    names = [line.strip() for line in read_text(path).splitlines() if line.strip()]
    if not names:
        raise BreakfastError(f"the class names file {path} is empty")
    if label_map is not None:
        label_map.check_names(names, path)
    elif catalog is not None:
        unknown = [n for n in names if n not in catalog]
        if unknown:
            raise BreakfastError(f"{path}: class(es) not in the catalog: {', '.join(unknown[:5])} (a detector "
                                 "trained on other classes needs --label-map coco or a map file)")
    return names


def load_yolo(kind: str, rest: str, catalog=None, label_map=None) -> "YoloDetector":
    """``label_map``: a perception.label_map.LabelMap (its classes reported under their catalog
    names, every other class dropped), or None (the names must be catalog names)."""
    import cv2

    parts = [p.strip() for p in rest.split(",")] if rest else []
    if kind == "darknet":
        if len(parts) != 3 or not all(parts):
            raise BreakfastError("--detector darknet needs CFG,WEIGHTS,NAMES (three comma-separated paths)")
        cfg, weights, names = (Path(p) for p in parts)
        files, size = (cfg, weights, names), None
    else:
        if len(parts) not in (2, 3) or not all(parts):
            raise BreakfastError("--detector onnx needs MODEL,NAMES[,SIZE]")
        model, names = Path(parts[0]), Path(parts[1])
        try:
            size = int(parts[2]) if len(parts) == 3 else 640
        except ValueError:
            raise BreakfastError(f"--detector onnx: SIZE must be a whole number (got '{parts[2]}')") from None
        if not 32 <= size <= 4096:
            raise BreakfastError(f"--detector onnx: SIZE must be between 32 and 4096 pixels (got {size})")
        files = (model, names)
    for f in files:
        if not is_file(f):
            raise BreakfastError(f"--detector: no such file {f}")
    classes = _read_names(names, catalog, label_map)
    if kind == "darknet":
        size = _darknet_size(cfg)  # checked before OpenCV reads the weights
    try:
        if kind == "darknet":
            net = cv2.dnn.readNetFromDarknet(str(cfg), str(weights))
        else:
            net = cv2.dnn.readNetFromONNX(str(model))
    except cv2.error as exc:
        first = str(exc).strip().splitlines()[-1][:160] if str(exc).strip() else "unreadable"
        raise BreakfastError(f"--detector {kind}: OpenCV cannot load the model ({first})") from None
    net.setPreferableBackend(cv2.dnn.DNN_BACKEND_OPENCV)
    net.setPreferableTarget(cv2.dnn.DNN_TARGET_CPU)
    labels = [label_map.mapping.get(c) for c in classes] if label_map is not None else list(classes)
    return YoloDetector(net, classes, kind, size, labels)


def _darknet_size(cfg: Path) -> tuple[int, int]:
    from breakfast_cli.base.yamlio import read_text

    w = h = 416
    for line in read_text(cfg).splitlines():
        key, _, value = line.partition("=")
        key = key.strip()
        if key in ("width", "height"):
            try:
                if key == "width":
                    w = int(value)
                else:
                    h = int(value)
            except ValueError:
                raise BreakfastError(f"{cfg}: {key} must be a number") from None
            if not 32 <= (w if key == "width" else h) <= 4096:
                raise BreakfastError(f"{cfg}: {key} must be between 32 and 4096 pixels")
        if line.strip().startswith("[") and line.strip() != "[net]" and line.strip() != "[network]":
            break
    return (w, h)


class YoloDetector:
    name = "yolo"

    def __init__(self, net, classes, kind, size, labels=None):
        self.net, self.classes, self.kind = net, classes, kind
        # the catalog name each class is reported as; None: dropped (not in the --label-map)
        self.labels = list(classes) if labels is None else labels
        self.size = size if isinstance(size, tuple) else (size, size)
        self.out_names = net.getUnconnectedOutLayersNames()
        self.last_ms = 0.0

    def _rows(self, outs, w, h):
        """-> boxes (x, y, w, h pixels), scores, class ids."""
        boxes, scores, ids = [], [], []
        for out in outs:
            out = np.asarray(out)
            if self.kind == "onnx":
                out = out.reshape(out.shape[-2], out.shape[-1]) if out.ndim >= 2 else out
                nc = len(self.classes)
                if out.shape[0] == 4 + nc and out.shape[1] != 4 + nc:  # YOLOv8: 4+C x N
                    out = out.T
                    xywh, cls = out[:, :4], out[:, 4:]
                    conf = cls
                else:  # YOLOv5: N x 5+C
                    xywh, conf = out[:, :4], out[:, 5:] * out[:, 4:5]
                sx, sy = w / self.size[0], h / self.size[1]
                xywh = xywh * np.array([sx, sy, sx, sy])
            else:
                out = out.reshape(-1, out.shape[-1])
                xywh = out[:, :4] * np.array([w, h, w, h])
                conf = out[:, 5:]
            if conf.shape[1] != len(self.classes):
                raise BreakfastError(
                    f"--detector: the model predicts {conf.shape[1]} classes but the names file lists "
                    f"{len(self.classes)}")
            k = np.argmax(conf, axis=1)
            s = conf[np.arange(len(conf)), k]
            keep = s >= CONF_THRESHOLD
            for (cx, cy, bw, bh), ki, si in zip(xywh[keep], k[keep], s[keep]):
                boxes.append([int(round(cx - bw / 2)), int(round(cy - bh / 2)), int(round(bw)), int(round(bh))])
                scores.append(float(si))
                ids.append(int(ki))
        return boxes, scores, ids

    def detect(self, rgb, depth=None, intr=None, pose=None) -> list[Detection]:
        import cv2

        check_image(rgb, depth)
        t0 = time.perf_counter()
        h, w = rgb.shape[:2]
        blob = cv2.dnn.blobFromImage(rgb, 1 / 255.0, self.size, swapRB=False, crop=False)
        self.net.setInput(blob)
        outs = self.net.forward(self.out_names)
        boxes, scores, ids = self._rows(outs, w, h)
        # unmapped classes go before suppression: a dropped class's box must not hide a kept one
        kept = [i for i, k in enumerate(ids) if self.labels[k] is not None]
        boxes, scores, ids = [boxes[i] for i in kept], [scores[i] for i in kept], [ids[i] for i in kept]
        keep = cv2.dnn.NMSBoxes(boxes, scores, CONF_THRESHOLD, NMS_IOU) if boxes else []
        keep = np.asarray(keep).reshape(-1)
        cut = None
        if depth is not None and intr is not None and pose is not None:
            from breakfast_cli.perception.segment import cut_scene

            cut = cut_scene(depth, intr, pose)
        dets = []
        for i in keep:
            box = tuple(boxes[i])
            pos = self._lift(box, cut, depth, intr, pose) if cut is not None else None
            dets.append(Detection(self.labels[ids[i]], scores[i], box, pos))
        self.last_ms = (time.perf_counter() - t0) * 1000.0
        return nms(dets)

    @staticmethod
    def _lift(box, cut, depth, intr, pose):
        from breakfast_cli.perception.features import lift, top_height
        from breakfast_cli.perception.segment import backproject

        x, y, bw, bh = box
        best, best_n = None, 0
        for seg in cut.segments:
            inside = np.count_nonzero((seg.xs >= x) & (seg.xs < x + bw) & (seg.ys >= y) & (seg.ys < y + bh))
            if inside > best_n:
                best, best_n = seg, inside
        if best is not None and cut.plane is not None:
            table_z = -cut.plane[1] / cut.plane[0][2]
            return tuple(float(v) for v in lift(best, table_z, top_height(best)))
        cx, cy = int(np.clip(x + bw // 2, 0, depth.shape[1] - 1)), int(np.clip(y + bh // 2, 0, depth.shape[0] - 1))
        r = max(2, min(bw, bh) // 6)
        patch = depth[max(0, cy - r):cy + r + 1, max(0, cx - r):cx + r + 1]
        patch = patch[patch > 0]
        if patch.size == 0:
            return None
        z = float(np.median(patch))
        d = depth.copy()
        d[cy, cx] = z
        return tuple(float(v) for v in backproject(d, intr, pose, np.array([cy]), np.array([cx]))[0])
