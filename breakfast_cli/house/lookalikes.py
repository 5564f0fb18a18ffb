"""Things a household has that are no catalog object but look like one: an oat drink in the
milk's carton, a mug of the cup's size, a muesli box beside the cereal, jars of other spreads.

    obj = lookalike_design(rng, catalog.get("milk"), "oat_drink_0", held_out=False)

A design takes a catalog object's shape and (within SIZE_JITTER) its size, and a fresh
appearance: body and print colours, label style, pattern, lid; half of them (BRAND_SHARE)
are another brand of the same thing, keeping the object's body colour and label style.  Appearances come in two
disjoint halves so that a detector can be trained on one and tested on the other:

- print colours: hues in HUE_BANDS bands round the colour wheel, the even bands for
  training (`held_out=False`), the odd bands held out; near-neutral colours (white, grey,
  black: what cartons, mugs and lids mostly are) in both halves, their hue does not tell them
  apart; a brand's body colour is the object's own in both;
- patterns: TRAIN_PATTERNS and HELD_OUT_PATTERNS share none.

A design is redrawn while its print is too close to the catalog object's own (the same
pattern and a ground colour within COPY_TOL): a look-alike must not be a copy.  Plain data,
no simulator: the detector's training (synthetic/) and the world's layouts (world/layouts.py)
both draw from here, from their own seeds.
"""

from __future__ import annotations

import colorsys
import math

from breakfast_cli.house.catalog import LABEL_STYLES, CatalogObject, Label

HUE_BANDS = 12
TRAIN_PATTERNS = ("plain", "stripes", "dots")
HELD_OUT_PATTERNS = ("checks", "waves", "speckle")
SIZE_JITTER = 0.10  # each extent within +-10 % of the catalog object's (inside the detector's height check)
COPY_TOL = 0.3  # RGB distance under which a same-pattern print counts as the object's own
NEUTRAL_SHARE = 0.4
BRAND_SHARE = 0.5  # look-alikes that keep the object's body colour and label style (another brand)
MAX_DRAWS = 20
# the kinds a layout asks for by name: (what it is, the catalog object it resembles)
KINDS = (("oat_drink", "milk"), ("mug", "cup"), ("muesli", "cereal"), ("spread_jar", "honey"),
         ("spread_jar", "jam"), ("spread_jar", "peanut_butter"), ("oat_drink", "juice"))


def _colour(rng, held_out: bool) -> tuple[float, float, float]:
    if rng.random() < NEUTRAL_SHARE:
        h, s, v = rng.uniform(0, 1), rng.uniform(0, 0.1), rng.uniform(0.15, 1.0) ** 0.5
    else:
        band = 2 * int(rng.integers(HUE_BANDS // 2)) + (1 if held_out else 0)
        h = (band + rng.uniform(0, 1)) / HUE_BANDS
        s, v = rng.uniform(0.35, 1.0), rng.uniform(0.3, 1.0)
    return tuple(round(c, 3) for c in colorsys.hsv_to_rgb(h, s, v))


def _near(rng, rgb, spread: float = 0.06) -> tuple[float, float, float]:
    """A colour within `spread` of `rgb` per channel (another batch of the same carton)."""
    return tuple(round(float(min(1.0, max(0.0, c + rng.uniform(-spread, spread)))), 3) for c in rgb)


def _is_copy(label: Label | None, colour, of: CatalogObject) -> bool:
    if of.label is None:
        return label is None and math.dist(colour, of.colour) < COPY_TOL
    return label is not None and label.pattern == of.label.pattern and math.dist(label.colour, of.label.colour) < COPY_TOL


def lookalike_design(rng, of: CatalogObject, name: str, held_out: bool) -> CatalogObject:
    """A non-catalog object of `of`'s shape and about its size, with an appearance from the
    training half (`held_out=False`) or the held-out half."""
    size = tuple(round(float(v * rng.uniform(1 - SIZE_JITTER, 1 + SIZE_JITTER)), 4) for v in of.size)
    if of.shape in ("cylinder", "hollow_cylinder", "sphere"):
        size = (size[0], size[0], size[2] if of.shape != "sphere" else size[0])
    patterns = HELD_OUT_PATTERNS if held_out else TRAIN_PATTERNS
    # half of them are another brand of the same thing: its body colour and label style, a
    # print of their own (an oat drink in the milk's white carton); the others anything
    brand = rng.random() < BRAND_SHARE
    for _ in range(MAX_DRAWS):
        colour = _near(rng, of.colour) if brand else _colour(rng, held_out)
        label = None
        if of.shape in ("box", "cylinder"):
            style = of.label.style if brand and of.label is not None else str(rng.choice(LABEL_STYLES))
            label = Label(_colour(rng, held_out), style, _colour(rng, held_out),
                          str(rng.choice(patterns)), _colour(rng, held_out) if of.label and of.label.lid else None,
                          bool(rng.random() < 0.8))
        if not _is_copy(label, colour, of):
            break
    return CatalogObject(name, "utensil", False, of.shape, size, colour, of.mass, label)


def label_doc(label: Label | None) -> dict | None:
    """A design's label in the scene file's form (house/scene.py's distractor `label`)."""
    if label is None:
        return None
    doc = {"colour": list(label.colour), "style": label.style, "pattern": label.pattern,
           "text": label.text}
    if label.ink is not None:
        doc["ink"] = list(label.ink)
    if label.lid is not None:
        doc["lid"] = list(label.lid)
    return doc


# Held-out appearances of the catalog's own objects (perception eval --appearances): the
# object itself, as the robot's user may own it, in a dress the detector never saw.
APPEARANCE_KINDS = ("batch", "brand")
BATCH_SPREAD = 0.08  # per RGB channel: another batch or printing of the same carton
VARIETY_SPREAD = 0.12  # per RGB channel: another variety of a fruit (no brand to change)


def held_out_appearance(rng, obj: CatalogObject, kind: str) -> CatalogObject:
    """`obj` (its name, shape, size and mass) in an appearance never used in training:
    "batch", its own print and body in colours shifted within BATCH_SPREAD a channel; "brand",
    another brand of it, a print from the held-out hue bands and patterns on its own body
    colour and label style (a vessel without a print: a body colour from the held-out bands;
    a fruit: another variety, within VARIETY_SPREAD)."""
    if kind not in APPEARANCE_KINDS:
        raise ValueError(f"unknown appearance kind {kind!r}")
    lab = obj.label
    if kind == "batch":
        colour = _near(rng, obj.colour, BATCH_SPREAD)
        label = None if lab is None else Label(
            _near(rng, lab.colour, BATCH_SPREAD), lab.style, None if lab.ink is None else _near(rng, lab.ink, BATCH_SPREAD),
            lab.pattern, None if lab.lid is None else _near(rng, lab.lid, BATCH_SPREAD), lab.text)
    elif lab is not None:
        colour = _near(rng, obj.colour)
        label = Label(_colour(rng, True), lab.style, _colour(rng, True), str(rng.choice(HELD_OUT_PATTERNS)),
                      _colour(rng, True) if lab.lid else None, lab.text)
    elif obj.is_food:
        colour, label = _near(rng, obj.colour, VARIETY_SPREAD), None
    else:
        colour, label = _colour(rng, True), None
    return CatalogObject(obj.name, obj.kind, obj.graspable, obj.shape, obj.size, colour, obj.mass, label)
