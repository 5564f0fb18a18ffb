"""The environment's action and observation encodings, from a catalog and a scene.

Action: MultiDiscrete([6, A, S]) = (verb, target, slot), A = max(tables, catalog objects,
MAX_DETECTIONS), S = the dining table's slots.  Components a verb does not use are ignored;
a target out of range for its verb is an invalid action (nothing happens, info says why).

    verb 0 navigate  target = table index (scene order)    drive to its approach pose
    verb 1 look      target = catalog index of an object   look for it on the table the robot is at
    verb 2 pick      target = k                            pick the k-th detection of the last look
    verb 3 place     slot                                  set what is in the hand down at that slot
    verb 4 ask_user  target = catalog index, slot          the user brings an object the robot
                                                           cannot grasp (catalog) to that slot
    verb 5 done      -                                     the robot says the table is laid

Observation (Dict), only what the robot's own sensors and estimates give:
    rgb      HxWx3 uint8   the head camera after the action (camera mode: qvga 320x240 or vga)
    depth    HxW float32   metres, 0 = no reading (the sensor's 0.35-4 m range)
    base     (3,) float32  the robot's ESTIMATED base pose x, y, yaw (localiser, not the truth)
    joints   (3,) float32  head pan, head tilt, torso lift as its encoders read them
    gripper  (1,) float32  finger opening (m) from the finger encoders
    holding  Discrete(2)   touch: both pads on something and the fingers not shut
    table    Discrete(T+1) the table it last drove to (T: none / unknown after a failed drive)
    det_label, det_score, det_xyz   the last look's detections, most confident first, up to
             MAX_DETECTIONS (label = catalog index, C = empty; xyz = where it perceived them)
    request  MultiBinary(C) the requested breakfast, multi-hot over the catalog
    slots    MultiBinary(S) the slots it has set something at (its belief, or the user's)
    last_ok  Discrete(2)   whether the last action succeeded, as the robot judged it
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

VERBS = ("navigate", "look", "pick", "place", "ask_user", "done")
MAX_DETECTIONS = 16  # a table's view holds a handful of objects; the cluttered household's under 16


@dataclass(frozen=True)
class Layout:
    tables: tuple[str, ...]
    objects: tuple[str, ...]  # the catalog's names, in catalog order
    slots: int
    dining: str
    width: int
    height: int

    @classmethod
    def of(cls, catalog, scene, camera: str = "qvga") -> "Layout":
        from breakfast_cli.body.camera import CAMERA_MODES

        intr = CAMERA_MODES[camera]
        return cls(tuple(scene.tables), tuple(catalog.names), len(scene.dining.slots), scene.dining.name,
                   intr.width, intr.height)

    @property
    def targets(self) -> int:
        return max(len(self.tables), len(self.objects), MAX_DETECTIONS)

    def action_space(self):
        from gymnasium import spaces

        return spaces.MultiDiscrete([len(VERBS), self.targets, self.slots])

    def observation_space(self):
        from gymnasium import spaces

        from breakfast_cli.body.camera import MAX_RANGE

        c, k, inf = len(self.objects), MAX_DETECTIONS, np.inf
        return spaces.Dict({
            "rgb": spaces.Box(0, 255, (self.height, self.width, 3), np.uint8),
            "depth": spaces.Box(0.0, MAX_RANGE, (self.height, self.width), np.float32),
            "base": spaces.Box(-inf, inf, (3,), np.float32),
            "joints": spaces.Box(-inf, inf, (3,), np.float32),
            "gripper": spaces.Box(0.0, 1.0, (1,), np.float32),
            "holding": spaces.Discrete(2),
            "table": spaces.Discrete(len(self.tables) + 1),
            "det_label": spaces.MultiDiscrete([c + 1] * k),
            "det_score": spaces.Box(0.0, 1.0, (k,), np.float32),
            "det_xyz": spaces.Box(-inf, inf, (k, 3), np.float32),
            "request": spaces.MultiBinary(c),
            "slots": spaces.MultiBinary(self.slots),
            "last_ok": spaces.Discrete(2),
        })

    # -- actions ---------------------------------------------------------------------------
    def action(self, verb: str, target: int = 0, slot: int = 0) -> np.ndarray:
        """The encoded action, e.g. layout.action("look", layout.objects.index("cup"))."""
        return np.array([VERBS.index(verb), target, slot], dtype=np.int64)

    def decode(self, action) -> tuple[str, int, int]:
        a = np.asarray(action, dtype=np.int64).reshape(-1)
        if a.shape != (3,):
            raise ValueError(f"an action is (verb, target, slot), got shape {np.shape(action)}")
        verb, target, slot = (int(v) for v in a)
        if not 0 <= verb < len(VERBS):
            raise ValueError(f"verb {verb} is not one of 0..{len(VERBS) - 1}")
        return VERBS[verb], target, slot

    def table_index(self, name: str | None) -> int:
        return self.tables.index(name) if name is not None else len(self.tables)
