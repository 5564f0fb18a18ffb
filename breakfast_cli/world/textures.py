"""Printed labels: a deterministic procedural texture per labelled object, on a UV-mapped mesh.

    img = texture_image(obj)            # H x W x 3 uint8 RGB atlas, from the catalog entry alone
    vis, tex = textured_visual(obj, client_id)   # a pybullet visual shape and its texture id
    body = createMultiBody(..., baseVisualShapeIndex=vis); changeVisualShape(body, -1, textureUniqueId=tex)

The texture is painted from `obj.label` (catalog.Label: its colour, style, ink, pattern, lid,
text); whatever the entry leaves open - the band's exact height, where the logo sits, the
lengths of the small-print rows - is drawn from an RNG seeded by a hash of the whole entry,
so the same entry always gives the same picture on every machine and a changed entry a new
one.  Images are cached as PNG files under the user's cache directory (pybullet's
loadTexture reads files only), keyed by that hash.

The atlas (ATLAS_W x ATLAS_H) holds the side wrap in its left three quarters (u runs once
round the object, v from the top edge down) and the top and bottom faces in the right
quarter.  Each region is painted at SCALE pixels per millimetre of the real surface and then
resized into its place, so print keeps its real proportions on any object.  Collision shapes
stay the primitives of sim/objects.py; only the look changes.
"""

from __future__ import annotations

import colorsys
import hashlib
import json
import math
import os
from pathlib import Path

import numpy as np

from breakfast_cli.catalog import CatalogObject

GENERATOR_VERSION = 1  # bump when the painting changes: old cache files are then ignored
ATLAS_W, ATLAS_H = 512, 256
SIDE_W = 384  # side wrap: columns [0, SIDE_W); top: the right quarter's upper half; bottom: lower
SCALE = 2.0  # px per mm while painting
INSET = 2  # px kept clear at region borders (no bleeding across a seam)
CYLINDER_SEGMENTS = 32


# -- painting (pure numpy/cv2) -------------------------------------------------------------

def entry_digest(obj: CatalogObject) -> str:
    """A stable hash of everything that shapes the picture."""
    doc = {"v": GENERATOR_VERSION, "atlas": [ATLAS_W, ATLAS_H, SIDE_W, SCALE], "name": obj.name, "shape": obj.shape, "size": [round(v, 5) for v in obj.size],
           "colour": [round(v, 4) for v in obj.colour], "label": None}
    if obj.label is not None:
        lab = obj.label
        doc["label"] = {"colour": lab.colour, "style": lab.style, "ink": lab.ink, "pattern": lab.pattern,
                        "lid": lab.lid, "text": lab.text}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:20]


def _u8(rgb) -> tuple[int, int, int]:
    return tuple(int(round(255 * float(c))) for c in rgb)


def _ink(label) -> tuple[float, float, float]:
    if label.ink is not None:
        return label.ink
    r, g, b = label.colour
    return (0.08, 0.08, 0.08) if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else (0.97, 0.97, 0.97)


def _darker(rgb, f=0.7):
    return tuple(c * f for c in rgb)


def _accent(rgb):
    """A colour for the logo: the label's hue turned a third of the way round, kept vivid."""
    h, s, v = colorsys.rgb_to_hsv(*rgb)
    return colorsys.hsv_to_rgb((h + 0.33) % 1.0, max(s, 0.6), max(v, 0.6))


def _blend(canvas, mask, rgb, alpha):
    col = np.array(_u8(rgb), np.float32)
    sel = mask.astype(bool)
    canvas[sel] = (canvas[sel] * (1 - alpha) + col * alpha).astype(np.uint8)


def _pattern(canvas, box, pattern, ink, rng):
    """The label's printed ground pattern in `ink`, inside box = (x0, y0, x1, y1) px."""
    x0, y0, x1, y1 = box
    if pattern == "plain" or x1 <= x0 or y1 <= y0:
        return
    h, w = y1 - y0, x1 - x0
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32) / SCALE  # mm
    region = canvas[y0:y1, x0:x1]
    if pattern == "stripes":
        _blend(region, (yy % 8.0) < 3.0, ink, 0.65)
    elif pattern == "checks":  # gingham: half-tone bands both ways, darker where they cross
        _blend(region, (xx % 10.0) < 5.0, ink, 0.4)
        _blend(region, (yy % 10.0) < 5.0, ink, 0.4)
    elif pattern == "dots":
        row = np.floor(yy / 9.0)
        cx = (xx + 4.5 * (row % 2)) % 9.0 - 4.5
        cy = yy % 9.0 - 4.5
        _blend(region, cx * cx + cy * cy < 2.6 ** 2, ink, 0.75)
    elif pattern == "waves":
        phase = rng.uniform(0, 2 * math.pi)
        d = (yy - 2.0 * np.sin(xx * 2 * math.pi / 12.0 + phase)) % 7.0
        _blend(region, d < 1.6, ink, 0.8)
    elif pattern == "speckle":
        _blend(region, rng.random((h, w)) < 0.08, ink, 0.6)


def _print(canvas, box, name, ink, rng):
    """The name in capitals, rows of small print under it and a logo, fitted into box."""
    import cv2

    x0, y0, x1, y1 = box
    w, h = x1 - x0, y1 - y0
    if w < 8 * SCALE or h < 8 * SCALE:
        return
    ink8 = _u8(ink)
    word = name.replace("_", " ").upper()
    font = cv2.FONT_HERSHEY_SIMPLEX
    (tw, th), _ = cv2.getTextSize(word, font, 1.0, 2)
    scale = min(0.8 * w / tw, 0.3 * h / th)
    thick = max(1, int(round(scale * 2.2)))
    (tw, th), base = cv2.getTextSize(word, font, scale, thick)
    ty = y0 + int(0.12 * h) + th
    cv2.putText(canvas, word, (x0 + (w - tw) // 2, ty), font, scale, ink8, thick, cv2.LINE_AA)
    # small print: bars of seeded lengths, like lines of text too small to read
    bar_h = max(2, int(1.2 * SCALE))
    y = ty + base + int(2.5 * SCALE)
    for _ in range(int(rng.integers(2, 4))):
        if y + bar_h > y1 - int(0.08 * h):
            break
        length = int(w * rng.uniform(0.35, 0.75))
        start = x0 + (w - length) // 2
        cv2.rectangle(canvas, (start, y), (start + length, y + bar_h), ink8, -1)
        y += int(bar_h * 2.4)
    # a logo, where it does not cover the name
    r = int(min(w, h) * rng.uniform(0.1, 0.16))
    cx = x0 + int(w * rng.choice([0.18, 0.82]))
    cy = y1 - r - int(0.06 * h)
    if cy - r > ty + base:
        accent = _u8(_accent(ink if sum(ink) < 1.5 else (0.9, 0.2, 0.2)))
        if rng.random() < 0.5:
            cv2.circle(canvas, (cx, cy), r, accent, -1, cv2.LINE_AA)
        else:
            pts = np.array([[cx, cy - r], [cx + r, cy], [cx, cy + r], [cx - r, cy]], np.int32)
            cv2.fillConvexPoly(canvas, pts, accent, cv2.LINE_AA)


def side_faces(obj: CatalogObject) -> list[tuple[float, float]]:
    """The wrap's stretches in metres along the perimeter, one per flat face (a box's four
    sides in the mesh's order +x, +y, -x, -y), or one stretch for a round side."""
    sx, sy, _ = obj.size
    if obj.shape == "box":
        widths = [sy, sx, sy, sx]
        edges = np.concatenate([[0.0], np.cumsum(widths)])
        return [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]
    return [(0.0, math.pi * min(sx, sy))]


def _perimeter(obj) -> float:
    return side_faces(obj)[-1][1]


def _paint_side(obj: CatalogObject, rng) -> np.ndarray:
    lab = obj.label
    height_mm = obj.size[2] * 1000
    W, H = int(round(_perimeter(obj) * 1000 * SCALE)), int(round(height_mm * SCALE))
    canvas = np.empty((H, W, 3), np.uint8)
    canvas[:] = _u8(obj.colour)
    ink = _ink(lab)
    lid_px = 0
    if lab.lid is not None and obj.shape == "cylinder":  # the lid's rim, knurled
        lid_px = int(round(0.14 * H))
        canvas[:lid_px] = _u8(lab.lid)
        for x in range(0, W, int(3 * SCALE)):
            canvas[:lid_px, x:x + int(SCALE)] = _u8(_darker(lab.lid, 0.8))
    # the label's vertical extent
    if lab.style == "wrap":
        y0, y1 = lid_px + int(0.04 * H), H - int(0.04 * H)
    else:
        mid = rng.uniform(0.45, 0.58)  # from the bottom, as a fraction of the height
        half = rng.uniform(0.17, 0.24) if lab.style == "band" else rng.uniform(0.26, 0.33)
        y0 = max(lid_px + 2, int(H * (1 - mid - half)))
        y1 = min(H - 2, int(H * (1 - mid + half)))
    # its horizontal stretches
    faces = side_faces(obj)
    px = [(int(round(a * 1000 * SCALE)), int(round(b * 1000 * SCALE))) for a, b in faces]
    if lab.style == "panel":
        if obj.shape == "box":  # the two widest faces
            widest = max(b - a for a, b in px)
            spans = [(a, b) for a, b in px if b - a >= widest - 1]
            spans = [(a + int(0.06 * (b - a)), b - int(0.06 * (b - a))) for a, b in spans]
        else:  # a jar's label: most of the way round
            spans = [(int(0.08 * W), int(0.78 * W))]
    else:
        spans = [(0, W)]
    for a, b in spans:
        canvas[y0:y1, a:b] = _u8(lab.colour)
        _pattern(canvas, (a, y0, b, y1), lab.pattern, ink, rng)
    if lab.style == "band":  # thin ink rules edging it
        rule = max(1, int(0.8 * SCALE))
        canvas[y0:y0 + rule] = _u8(ink)
        canvas[y1 - rule:y1] = _u8(ink)
    if lab.text:
        # the name on every flat face a label covers; on a round side twice, half a turn apart
        if obj.shape == "box":
            targets = [(max(a, fa), min(b, fb)) for fa, fb in px for a, b in spans if min(b, fb) - max(a, fa) > 0]
        else:
            a, b = spans[0]
            if lab.style == "panel":
                targets = [(a, b)]
            else:
                targets = [(int(0.05 * W), int(0.45 * W)), (int(0.55 * W), int(0.95 * W))]
        for a, b in targets:
            _print(canvas, (a + int(0.06 * (b - a)), y0, b - int(0.06 * (b - a)), y1), obj.name, ink, rng)
    return canvas


def _paint_cap(obj: CatalogObject, rng, top: bool) -> np.ndarray:
    """Top (or bottom) face, x along columns and y along rows of the object frame."""
    import cv2

    sx, sy, _ = obj.size
    if obj.shape == "cylinder":
        sx = sy = min(sx, sy)
    W, H = int(round(sx * 1000 * SCALE)), int(round(sy * 1000 * SCALE))
    canvas = np.empty((H, W, 3), np.uint8)
    canvas[:] = _u8(obj.colour)
    lab = obj.label
    if not top or lab.lid is None:
        return canvas
    if obj.shape == "cylinder":  # a screw lid over the whole top, a pressed ring in it
        canvas[:] = _u8(lab.lid)
        cv2.circle(canvas, (W // 2, H // 2), int(0.36 * min(W, H)), _u8(_darker(lab.lid, 0.78)),
                   max(1, int(1.5 * SCALE)), cv2.LINE_AA)
    else:  # a carton's pouring spout, off-centre
        r = int(0.22 * min(W, H))
        off = int(rng.uniform(0.15, 0.25) * W)
        cv2.circle(canvas, (W // 2 + off, H // 2), r, _u8(lab.lid), -1, cv2.LINE_AA)
        cv2.circle(canvas, (W // 2 + off, H // 2), r, _u8(_darker(lab.lid, 0.7)), max(1, int(SCALE)), cv2.LINE_AA)
    return canvas


def texture_image(obj: CatalogObject) -> np.ndarray:
    """The RGB atlas of a labelled box or cylinder (deterministic in its catalog entry)."""
    import cv2

    if obj.label is None:
        raise ValueError(f"'{obj.name}' has no label to print")
    rng = np.random.default_rng(int(entry_digest(obj), 16))
    atlas = np.empty((ATLAS_H, ATLAS_W, 3), np.uint8)
    atlas[:] = _u8(obj.colour)
    side = _paint_side(obj, rng)
    atlas[:, :SIDE_W] = cv2.resize(side, (SIDE_W, ATLAS_H), interpolation=cv2.INTER_AREA)
    q = ATLAS_W - SIDE_W
    for k, top in enumerate((True, False)):
        cap = _paint_cap(obj, rng, top)
        atlas[k * (ATLAS_H // 2):(k + 1) * (ATLAS_H // 2), SIDE_W:] = cv2.resize(
            cap, (q, ATLAS_H // 2), interpolation=cv2.INTER_AREA)
    return atlas


# -- the mesh --------------------------------------------------------------------------------

def _uv(col: float, row: float) -> list[float]:
    # TinyRenderer's v runs up from the image's last row
    return [col / ATLAS_W, 1.0 - row / ATLAS_H]


def _side_uv(s_frac: float, z_frac_from_top: float) -> list[float]:
    return _uv(INSET + s_frac * (SIDE_W - 2 * INSET), INSET + z_frac_from_top * (ATLAS_H - 2 * INSET))


def _cap_uv(fx: float, fy: float, top: bool) -> list[float]:
    """fx, fy in 0..1 across the face (x, y of the object frame)."""
    q = ATLAS_W - SIDE_W
    half = ATLAS_H // 2
    return _uv(SIDE_W + INSET + fx * (q - 2 * INSET), (0 if top else half) + INSET + fy * (half - 2 * INSET))


def mesh(obj: CatalogObject):
    """(vertices, indices, uvs, normals) of a box or upright cylinder of the catalog extents,
    centred on the bounding box, triangles counter-clockwise seen from outside."""
    sx, sy, sz = obj.size
    hz = sz / 2
    V, I, U, N = [], [], [], []

    def quad(corners, uvs, normal):
        base = len(V)
        V.extend(corners)
        U.extend(uvs)
        N.extend([normal] * 4)
        I.extend([base, base + 1, base + 2, base, base + 2, base + 3])

    perimeter = _perimeter(obj)
    if obj.shape == "box":
        hx, hy = sx / 2, sy / 2
        # +x, +y, -x, -y faces, each walked counter-clockwise round z (its tangent t)
        sides = [((1, 0), (0, 1), hx, hy), ((0, 1), (-1, 0), hy, hx), ((-1, 0), (0, -1), hx, hy),
                 ((0, -1), (1, 0), hy, hx)]
        for (n, t, dn, dt), (s0, s1) in zip(sides, side_faces(obj)):
            p0 = (n[0] * dn - t[0] * dt, n[1] * dn - t[1] * dt)
            p1 = (n[0] * dn + t[0] * dt, n[1] * dn + t[1] * dt)
            a, b = s0 / perimeter, s1 / perimeter
            quad([[p0[0], p0[1], -hz], [p1[0], p1[1], -hz], [p1[0], p1[1], hz], [p0[0], p0[1], hz]],
                 [_side_uv(a, 1), _side_uv(b, 1), _side_uv(b, 0), _side_uv(a, 0)], [n[0], n[1], 0.0])
        quad([[-hx, -hy, hz], [hx, -hy, hz], [hx, hy, hz], [-hx, hy, hz]],
             [_cap_uv(0, 0, True), _cap_uv(1, 0, True), _cap_uv(1, 1, True), _cap_uv(0, 1, True)], [0, 0, 1.0])
        quad([[-hx, -hy, -hz], [-hx, hy, -hz], [hx, hy, -hz], [hx, -hy, -hz]],
             [_cap_uv(0, 0, False), _cap_uv(0, 1, False), _cap_uv(1, 1, False), _cap_uv(1, 0, False)],
             [0, 0, -1.0])
        return V, I, U, N
    if obj.shape != "cylinder":
        raise ValueError(f"no labelled mesh for shape '{obj.shape}'")
    r = min(sx, sy) / 2
    n = CYLINDER_SEGMENTS
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        c0, s0, c1, s1 = math.cos(a0), math.sin(a0), math.cos(a1), math.sin(a1)
        base = len(V)
        V.extend([[r * c0, r * s0, -hz], [r * c1, r * s1, -hz], [r * c1, r * s1, hz], [r * c0, r * s0, hz]])
        U.extend([_side_uv(k / n, 1), _side_uv((k + 1) / n, 1), _side_uv((k + 1) / n, 0), _side_uv(k / n, 0)])
        N.extend([[c0, s0, 0.0], [c1, s1, 0.0], [c1, s1, 0.0], [c0, s0, 0.0]])
        I.extend([base, base + 1, base + 2, base, base + 2, base + 3])
    for top in (True, False):
        z = hz if top else -hz
        centre = len(V)
        V.append([0.0, 0.0, z])
        U.append(_cap_uv(0.5, 0.5, top))
        N.append([0.0, 0.0, 1.0 if top else -1.0])
        for k in range(n):
            a = 2 * math.pi * k / n
            V.append([r * math.cos(a), r * math.sin(a), z])
            U.append(_cap_uv(0.5 + 0.5 * math.cos(a), 0.5 + 0.5 * math.sin(a), top))
            N.append([0.0, 0.0, 1.0 if top else -1.0])
        for k in range(n):
            i, j = centre + 1 + k, centre + 1 + (k + 1) % n
            I.extend([centre, i, j] if top else [centre, j, i])
    return V, I, U, N


# -- files and pybullet ----------------------------------------------------------------------

def cache_dir() -> Path:
    """$BREAKFAST_CACHE, else the platform's user cache directory (textures/ in it)."""
    env = os.environ.get("BREAKFAST_CACHE")
    if env:
        return Path(env) / "textures"
    import platformdirs

    return Path(platformdirs.user_cache_dir("breakfast-cli")) / "textures"


def texture_file(obj: CatalogObject) -> Path:
    """The PNG of the object's texture, painted now if the cache does not hold it yet."""
    return cached_png(f"{obj.name}-{entry_digest(obj)}.png", lambda: texture_image(obj), f"the label texture of '{obj.name}'")


def cached_png(name: str, paint, what: str) -> Path:
    """The cache's PNG ``name`` (an RGB image that ``paint()`` makes, the same every time), written
    once, atomically (pybullet loads textures from files; a temporary file per load would be left
    behind by a process killed while loading)."""
    import tempfile

    import cv2

    for folder in (cache_dir(), Path(tempfile.gettempdir()) / "breakfast-cli-textures"):
        path = folder / name
        if path.is_file():
            return path
        try:
            folder.mkdir(parents=True, exist_ok=True)
            tmp = folder / f".{name}.{os.getpid()}.tmp.png"
            ok, data = cv2.imencode(".png", cv2.cvtColor(paint(), cv2.COLOR_RGB2BGR))
            if not ok:
                raise OSError("cv2 could not encode the texture")
            try:
                tmp.write_bytes(data.tobytes())  # in Python: a full or read-only cache is an OSError, no libpng noise
                os.replace(tmp, path)  # another process writing the same file writes the same bytes
            finally:
                tmp.unlink(missing_ok=True)
            return path
        except OSError:
            continue  # an unwritable cache: try the temporary directory
    from breakfast_cli.errors import BreakfastError

    raise BreakfastError(f"cannot write {what} in {cache_dir()} or in "
                         f"{Path(tempfile.gettempdir()) / 'breakfast-cli-textures'}: set BREAKFAST_CACHE to a "
                         "writable directory")


def textured_visual(obj: CatalogObject, client_id: int) -> tuple[int, int]:
    """(visual shape id, texture id) of a labelled object on `client_id`."""
    import pybullet as p

    V, I, U, N = mesh(obj)
    vis = p.createVisualShape(p.GEOM_MESH, vertices=V, indices=I, uvs=U, normals=N, rgbaColor=[1, 1, 1, 1],
                              physicsClientId=client_id)
    tex = p.loadTexture(str(texture_file(obj)), physicsClientId=client_id)
    if vis < 0 or tex < 0:
        raise RuntimeError(f"pybullet refused the textured model of '{obj.name}'")
    return vis, tex
