"""Decoys: random things that are no catalog object, to teach the detector what to reject.

    pool = DecoyPool(world.client, seed=0)      # POOL_SIZE random designs, some printed
    pool = DecoyPool(client, 0, catalog=cat)    # ... and LOOKALIKES_PER_OBJECT look-alikes of each
                                                # catalog object (house/lookalikes.py, training half)
    pool = lookalike_pool(client, cat, seed, held_out=True)   # only look-alikes, the held-out half
    body = pool.body(k, position, world_yaw)    # a static, render-only body of design k

Each design has a random shape (box, cylinder, sphere, open container), size, colour and,
for most boxes and cylinders, a random printed label (sim/textures.py) with a word from a
list of pantry goods.  They are drawn from the training seed, never from a scene file: the
household's own distractors (sim_scenes/household_cluttered.yaml) stay unseen in training,
so the cluttered evaluation measures how the reject class generalises.  A design's texture
and visual shape are loaded once per client and shared by every body made from it.
"""

from __future__ import annotations

import colorsys

import numpy as np

from breakfast_cli.house.catalog import LABEL_STYLES, PATTERNS, CatalogObject, Label

POOL_SIZE = 96
LOOKALIKES_PER_OBJECT = 3  # non-catalog look-alikes of each labelled or hollow catalog object
WORDS = ("rice", "flour", "pasta", "oats", "cocoa", "spice", "beans", "soup", "nuts", "soap", "crackers",
         "biscuits", "mustard", "vinegar", "syrup", "lentils", "candles", "batteries", "seeds", "chili")


def _colour(rng) -> tuple[float, float, float]:
    """Any colour, but a third of them near-neutral: white, grey, black and steel are what a
    kitchen's clutter is mostly made of (tins, bottles, appliances, paper)."""
    if rng.random() < 0.35:
        h, s, v = rng.uniform(0, 1), rng.uniform(0, 0.12), rng.uniform(0.1, 1.0) ** 0.5
    else:
        h, s, v = rng.uniform(0, 1), rng.uniform(0, 1) ** 0.7, rng.uniform(0.15, 1.0)
    return tuple(round(c, 3) for c in colorsys.hsv_to_rgb(h, s, v))


def random_design(rng, k: int) -> CatalogObject:
    shape = rng.choice(["box", "cylinder", "sphere", "hollow_cylinder"], p=[0.4, 0.35, 0.13, 0.12])
    if shape == "sphere":
        d = rng.uniform(0.03, 0.12)
        size = (d, d, d)
    elif shape == "hollow_cylinder":
        d = rng.uniform(0.06, 0.2)
        size = (d, d, rng.uniform(0.04, 0.15))
    elif shape == "cylinder":
        d = rng.uniform(0.03, 0.18)
        size = (d, d, rng.uniform(0.02, 0.30))
    else:
        size = (rng.uniform(0.03, 0.2), rng.uniform(0.03, 0.2), rng.uniform(0.015, 0.28))
    size = tuple(round(float(v), 4) for v in size)
    label = None
    if shape in ("box", "cylinder") and rng.random() < 0.65:
        label = Label(_colour(rng), str(rng.choice(LABEL_STYLES)), _colour(rng) if rng.random() < 0.6 else None,
                      str(rng.choice(PATTERNS)), _colour(rng) if rng.random() < 0.4 else None, bool(rng.random() < 0.7))
    name = f"{WORDS[k % len(WORDS)]}_{k}"
    return CatalogObject(name, "utensil", False, str(shape), size, _colour(rng), 0.1, label)


def lookalike_designs(catalog, seed: int, held_out: bool, per_object: int = LOOKALIKES_PER_OBJECT) -> list:
    """Look-alikes of every catalog object a print or an open top makes recognisable (the
    others, plain balls and flat cutlery, have nothing to copy), from their own RNG: the
    training half for training, the held-out half for evaluation (house/lookalikes.py)."""
    from breakfast_cli.house.lookalikes import lookalike_design

    rng = np.random.default_rng((seed, 0x100C, int(held_out)))
    out = []
    for obj in catalog.objects:
        if obj.label is None and obj.shape != "hollow_cylinder":
            continue
        for k in range(per_object):
            out.append(lookalike_design(rng, obj, f"like_{obj.name}_{k}", held_out))
    return out


class DecoyPool:
    def __init__(self, client: int, seed: int = 0, size: int = POOL_SIZE, catalog=None, extra=()):
        rng = np.random.default_rng((seed, 0xDEC0))
        self.client = client
        self.designs = [random_design(rng, k) for k in range(size)]
        if catalog is not None:
            self.designs += lookalike_designs(catalog, seed, held_out=False)
        self.designs += list(extra)
        self._visuals: dict[int, tuple[int, int]] = {}

    def __len__(self) -> int:
        return len(self.designs)

    def body(self, k: int, position, yaw: float) -> int:
        """A static body of design k with its bounding-box centre at `position`."""
        import pybullet as p

        from breakfast_cli.world.objects import create_parts_body, object_parts
        from breakfast_cli.world.textures import textured_visual

        obj = self.designs[k]
        if obj.label is not None and k not in self._visuals:  # one mesh and texture per design
            self._visuals[k] = textured_visual(obj, self.client)
        vis, tex = self._visuals.get(k, (None, None))
        body = create_parts_body(object_parts(obj), self.client, 0.0, (*obj.colour, 1.0), position, yaw, visual=vis)
        if tex is not None:
            p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=self.client)
        return body


def lookalike_pool(client: int, catalog, seed: int, held_out: bool) -> DecoyPool:
    """A pool of look-alikes only (for evaluation): the held-out or the training half."""
    return DecoyPool(client, seed, size=0, extra=lookalike_designs(catalog, seed, held_out))
