"""Catalog objects re-dressed for a capture in appearances never used in training
(house/lookalikes.held_out_appearance), for `perception eval --appearances batch|brand`.

    pool = AppearancePool(world, "brand", seed)    # PER_OBJECT designs per catalog object
    pool.dress(name, rng)     # the body of `name` in one of its designs (its texture or colour)
    pool.undress_all()        # every body back in its catalog appearance

A design keeps the object's shape, size and mesh (a labelled one's UV layout depends on its
shape and size only), so only the texture or the colour changes; the label mask, and so the
truth, is untouched.  Textures are loaded once per design.
"""

from __future__ import annotations

import numpy as np

PER_OBJECT = 4  # designs per catalog object and kind


class AppearancePool:
    def __init__(self, world, kind: str, seed: int, per_object: int = PER_OBJECT):
        from breakfast_cli.house.lookalikes import held_out_appearance

        self.world = world
        self.kind = kind
        rng = np.random.default_rng((seed, 0xA99E, len(kind)))
        self.designs = {o.name: [held_out_appearance(rng, o, kind) for _ in range(per_object)]
                        for o in world.catalog.objects}
        self._textures: dict[tuple[str, int], int] = {}
        self._dressed: set[str] = set()

    def _texture(self, obj, key) -> int:
        import pybullet as p

        from breakfast_cli.world.textures import texture_file

        if key not in self._textures:
            self._textures[key] = p.loadTexture(str(texture_file(obj)), physicsClientId=self.world.client)
        return self._textures[key]

    def _apply(self, name: str, obj, key) -> None:
        import pybullet as p

        body = self.world.bodies[name]
        if obj.label is not None:
            p.changeVisualShape(body, -1, textureUniqueId=self._texture(obj, key), physicsClientId=self.world.client)
        else:
            p.changeVisualShape(body, -1, rgbaColor=[*obj.colour, 1.0], physicsClientId=self.world.client)

    def dress(self, name: str, rng) -> None:
        k = int(rng.integers(len(self.designs[name])))
        self._apply(name, self.designs[name][k], (name, k))
        self._dressed.add(name)

    def undress_all(self) -> None:
        for name in sorted(self._dressed):
            self._apply(name, self.world.catalog.get(name), (name, -1))
        self._dressed.clear()
