"""Export synthetic captures as a detection dataset other tools train on (YOLO or COCO).

    check_export_dir(out)                           # before any rendering: new or empty
    summary = export_dataset(world, 100, "yolo", out, seed=0, protocol="arrangements")

Layouts (OUT is written whole into a hidden sibling, then renamed: an interrupted export
leaves no half dataset at OUT):

    yolo:  images/NNNNNN.png  labels/NNNNNN.txt ("cls cx cy w h", normalised to the image)
           data.yaml (ultralytics), obj.names + obj.data + train.txt (Darknet)
    coco:  images/NNNNNN.png  instances.json (images, annotations with bbox [x, y, w, h] in
           pixels, categories); file_name "NNNNNN.png" under info.image_root ("images")
    both:  depth/NNNNNN.png (16-bit, millimetres, 0 = no reading), cameras/NNNNNN.json
           (intrinsics and the world <- camera pose: the file `teach --camera` reads),
           export.json (what was rendered: seeds, tables, class list, the labelling rule)

Which objects are labelled: every catalog object showing at least MIN_VISIBLE_PX pixels
(scaled to the image size), on whichever table.  Objects cut by the image border are
labelled too, with the box of their visible part (COCO marks them "truncated": 1), as the
usual detection datasets do: a detector that saw them as background would learn to miss
partial views.  Objects showing fewer pixels (hidden behind others) are left out; so are
what is no catalog object (the cluttered household's distractors, the training decoys and
clutter shapes): they are the background a detector must learn to ignore.

Boxes come from the renderer's label mask (per-pixel body ids); the mask is not exported.
Images use training seeds (`dataset.train_seed`, even), never the odd seeds `perception
eval` scores on.  The tidy household's images are the mix `perception train` renders
(every other one crowded among decoys); the cluttered one is captured as it stands.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from breakfast_cli.errors import BreakfastError
from breakfast_cli.perception.dataset import MIN_VISIBLE_PX, household_capture, make_capture, train_seed
from breakfast_cli.world.camera import FETCH_HEAD

FORMATS = ("yolo", "coco")
COCO_IMAGE_ROOT = "images"  # instances.json's image directory, beside it
EXPORT_FORMAT_VERSION = 2  # 2: COCO file_name relative to info.image_root (1: "images/NNNNNN.png")


def check_format(fmt: str) -> str:
    if fmt not in FORMATS:
        from breakfast_cli.errors import closest

        raise BreakfastError(f"unknown --format '{fmt}'{closest(fmt, FORMATS)} (choices: {', '.join(FORMATS)})")
    return fmt


def check_export_dir(out: Path) -> None:
    """OUT must not exist yet, or be an empty directory: an export never mixes with old files."""
    out = Path(out)
    if out.exists():
        if not out.is_dir():
            raise BreakfastError(f"--out {out} exists and is not a directory")
        if any(out.iterdir()):
            raise BreakfastError(f"--out {out} is not empty: give a new or empty directory")


def labelled_objects(mask: np.ndarray, body_to_name: dict[int, str]) -> list[dict]:
    """The catalog objects of one label mask that get a box, in body order (see the module docstring)."""
    h, w = mask.shape
    min_px = int(round(MIN_VISIBLE_PX * w * h / (FETCH_HEAD.width * FETCH_HEAD.height)))
    ids, counts = np.unique(mask, return_counts=True)
    out = []
    for body, n in zip(ids.tolist(), counts.tolist()):
        if body not in body_to_name or n < min_px:
            continue
        ys, xs = np.nonzero(mask == body)
        x0, y0, x1, y1 = int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1
        cut = x0 == 0 or y0 == 0 or x1 == w or y1 == h
        out.append({"name": body_to_name[body], "box": [x0, y0, x1 - x0, y1 - y0], "pixels": int(n),
                    "truncated": cut})
    return out


def yolo_line(cls: int, box, w: int, h: int) -> str:
    """"cls cx cy w h", normalised, of the box's part inside the image: every value in [0, 1], as
    YOLO trainers require (a box over the border is cut at it, as its object's visible part is)."""
    x, y, bw, bh = box
    x0, x1 = min(max(x, 0), w), min(max(x + bw, 0), w)
    y0, y1 = min(max(y, 0), h), min(max(y + bh, 0), h)
    unit = lambda v: min(max(v, 0.0), 1.0)  # noqa: E731  (and no float rounding past an edge)
    return (f"{cls} {unit((x0 + x1) / 2 / w):.6f} {unit((y0 + y1) / 2 / h):.6f} "
            f"{unit((x1 - x0) / w):.6f} {unit((y1 - y0) / h):.6f}")


def _write_png(path: Path, image) -> None:
    import cv2

    ok, data = cv2.imencode(".png", image)  # encoded in memory: a full disk is Python's OSError, not libpng's
    if not ok:
        raise BreakfastError(f"cannot encode {path.name}")
    path.write_bytes(data.tobytes())


def captures(world, images: int, seed: int, protocol: str):
    """(image seed, Capture) for each image: training seeds, the `perception train` mix or the household."""
    pool = None
    if protocol == "arrangements":
        from breakfast_cli.perception.decoys import DecoyPool

        pool = DecoyPool(world.client, seed)
    for i in range(images):
        s = train_seed(seed, i)
        if protocol == "household":
            yield s, household_capture(world, s)
        else:  # as perception train: every other capture crowded among decoys, clutter shapes
            yield s, make_capture(world, s, clutter=True, crowded=i % 2 == 1, pool=pool)


def export_dataset(world, images: int, fmt: str, out: Path, seed: int = 0, protocol: str = "arrangements",
                   household: str = "tidy", progress=None) -> dict:
    """Render `images` captures and write them to `out` in `fmt` (see the module docstring)."""
    import cv2

    check_format(fmt)
    out = Path(out)
    check_export_dir(out)
    names = list(world.catalog.names)
    cls_of = {n: k for k, n in enumerate(names)}
    body_to_name = {b: n for n, b in world.bodies.items()}
    parent = Path(os.path.realpath(out)).parent  # beside where OUT (or the directory it links to) ends up
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name[:200]}.partial-", dir=parent))
    except OSError as exc:
        from breakfast_cli.outputs import os_error

        raise os_error(out, exc) from None
    os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it private; OUT gets a directory's usual mode
    t0 = time.perf_counter()
    try:
        for sub in ("images", "depth", "cameras") + (("labels",) if fmt == "yolo" else ()):
            (tmp / sub).mkdir()
        manifest_images, coco_images, coco_anns = [], [], []
        boxes = truncated = 0
        render_ms = 0.0
        for k, (s, cap) in enumerate(captures(world, images, seed, protocol)):
            stem = f"{k:06d}"
            f = cap.frame
            render_ms += f.render_ms
            h, w = f.rgb.shape[:2]
            objs = labelled_objects(f.label_mask, body_to_name)
            _write_png(tmp / "images" / f"{stem}.png", cv2.cvtColor(f.rgb, cv2.COLOR_RGB2BGR))
            _write_png(tmp / "depth" / f"{stem}.png", f.depth_mm())
            (tmp / "cameras" / f"{stem}.json").write_text(json.dumps(f.camera_doc(), indent=1) + "\n", encoding="utf-8")
            if fmt == "yolo":
                lines = [yolo_line(cls_of[o["name"]], o["box"], w, h) for o in objs]
                (tmp / "labels" / f"{stem}.txt").write_text("".join(line + "\n" for line in lines), encoding="utf-8")
            else:
                coco_images.append({"id": k + 1, "file_name": f"{stem}.png", "width": w, "height": h,
                                    "depth_file": f"depth/{stem}.png", "camera_file": f"cameras/{stem}.json"})
                for o in objs:
                    coco_anns.append({"id": len(coco_anns) + 1, "image_id": k + 1,
                                      "category_id": cls_of[o["name"]] + 1, "bbox": o["box"],
                                      "area": o["pixels"], "iscrowd": 0, "truncated": int(o["truncated"])})
            boxes += len(objs)
            truncated += sum(o["truncated"] for o in objs)
            manifest_images.append({"file": f"images/{stem}.png", "seed": s, "table": cap.table,
                                    "objects": [o["name"] for o in objs]})
            if progress:
                progress()
        if fmt == "yolo":
            _write_yolo_meta(tmp, names, images, out.absolute())
        else:
            # file_name is relative to the image root (COCO's convention: pycocotools, torchvision and
            # detectron2 take the image directory apart), which info names, relative to instances.json
            doc = {"info": {"description": f"breakfast-cli synthetic RGB-D captures, {household} household",
                            "version": str(EXPORT_FORMAT_VERSION), "image_root": COCO_IMAGE_ROOT,
                            "files": "file_name is relative to image_root; depth_file and camera_file to the "
                                     "directory of instances.json; image_root too"},
                   "images": coco_images, "annotations": coco_anns,
                   "categories": [{"id": k + 1, "name": n, "supercategory": world.catalog.get(n).kind}
                                  for k, n in enumerate(names)]}
            (tmp / "instances.json").write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
        manifest = {"format": fmt, "export_format_version": EXPORT_FORMAT_VERSION, "household": household,
                    "protocol": protocol, "seed": seed, "images": images, "classes": names,
                    "class_ids": "yolo: 0-based index into classes; coco: category_id = index + 1",
                    "labelled": f"catalog objects showing >= {MIN_VISIBLE_PX} pixels at 640x480 (scaled with "
                                "the image), truncated ones included; distractors, decoys and clutter unlabelled",
                    "depth": "16-bit PNG, millimetres, 0 = no reading",
                    "camera": "world <- camera: X_world = R @ X_cam + t; camera x right, y down, z forward (OpenCV); "
                              "u = fx * x / z + cx",
                    "captures": manifest_images}
        (tmp / "export.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
        _publish(tmp, out)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):  # ENOSPC and the like: one line, nothing left behind
            from breakfast_cli.outputs import os_error

            raise os_error(out, exc) from None
        raise
    seconds = time.perf_counter() - t0
    return {"out": str(out), "format": fmt, "household": household, "images": images, "boxes": boxes,
            "truncated_boxes": truncated, "classes": len(names), "seconds": round(seconds, 2), "render_seconds": round(render_ms / 1000.0, 2),
            "images_per_second": round(images / seconds, 2) if seconds > 0 else None}


def _publish(tmp: Path, out: Path) -> None:
    """Move the finished export onto OUT (or where OUT links to), which is missing or empty."""
    real = Path(os.path.realpath(out)) if out.is_symlink() else out
    try:
        if real.is_dir():
            real.rmdir()  # checked empty before the work; fails if another export filled it since
        os.rename(tmp, real)
    except OSError as exc:
        raise BreakfastError(f"--out {out}: cannot put the export there ({exc.strerror}): did another "
                             "export write it meanwhile? give a new or empty directory") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _write_yolo_meta(d: Path, names: list[str], images: int, final: Path) -> None:
    """obj.names, obj.data and train.txt for Darknet (run it from OUT: the paths are relative, and
    "./images/" holds the "/images/" Darknet swaps for "/labels/" to find a label file),
    data.yaml for ultralytics (its `path` absolute: ultralytics resolves a relative one against
    its own datasets directory, not the file's)."""
    from breakfast_cli.yamlio import dump_yaml

    (d / "obj.names").write_text("".join(n + "\n" for n in names), encoding="utf-8")
    (d / "train.txt").write_text("".join(f"./images/{k:06d}.png\n" for k in range(images)), encoding="utf-8")
    (d / "obj.data").write_text(f"classes = {len(names)}\ntrain = train.txt\nvalid = train.txt\n"
                                "names = obj.names\nbackup = backup/\n", encoding="utf-8")
    data = {"path": str(final), "train": "images", "val": "images", "nc": len(names),
            "names": {k: n for k, n in enumerate(names)}}
    (d / "data.yaml").write_text(
        "# ultralytics dataset file (breakfast perception export); for val, export a second set with another --seed\n" + dump_yaml(data),
        encoding="utf-8")
