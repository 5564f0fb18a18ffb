"""`teach --sim-place` with the robot's own eyes: the user sets the table, the robot looks.

    seen = see_sim_placement(scene, catalog, ["milk", "cup"], seed=0)   # SimTeach
    seen = look_at_placement(mind, table, detector)      # fused Detections, map positions

The user has set the objects on the dining table (the world's side, in its driver process:
breakfast_cli.sessions.world_process).  The robot stands at the table's approach, is told
where it stands (the realistic robot by hand, with a person's error), lets its laser settle its
belief, and looks at the table as its site marks it in a head sweep
(perception.observe.sweep_points) with its own head camera.  Each frame is stamped with the
camera pose the robot BELIEVES (its estimate, its head encoders with their offsets, its camera
mount with its error unless calibrated), so the learning error it reports is what this robot
would learn.  This process, the mind's, holds no world: pass ``scene`` None and ``scene_path``
(or nothing: the shipped household) and it holds no scene either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from breakfast_cli.perception.teaching import unique_in_catalog_order, check_placement

SETTLE_S = 1.5  # standing still: the laser's no-motion updates pull the told pose in
HEAD_SETTLE_S = 0.3  # after each head move, before the frame (the head's backlash settles)


def look_at_placement(mind, table, detector):
    """The robot's head sweep over ``table`` (its site's mark of it) from where it stands."""
    from breakfast_cli.perception.observe import TORSO, fuse, sweep_points

    mind.move_torso(TORSO)
    mind.step(SETTLE_S)
    per_view = []
    for point in sweep_points(table):
        mind.look_at(point)
        mind.step(HEAD_SETTLE_S)
        frame = mind.frame("vga")
        per_view.append(detector.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose))
    return fuse(per_view)


@dataclass
class SimTeach:
    placed: list[str]
    seen: list[str]  # catalog order, each label once
    detections: list  # fused Detections

    @property
    def learning_error(self) -> bool:
        return sorted(self.placed) != sorted(self.seen)

    @property
    def missed(self) -> list[str]:
        return [p for p in self.placed if p not in self.seen]

    @property
    def extra(self) -> list[str]:
        return [s for s in self.seen if s not in self.placed]


def see_sim_placement(scene, catalog, items, seed: int = 0, detector=None, robot: str = "realistic",
                      robot_seed: int = 0, camera_correction: dict | None = None, site=None,
                      scene_path=None) -> SimTeach:
    """The user places `items` on the dining table; the robot looks with its own camera
    (look_at_placement: from the pose it believes, its calibration error included), the world
    in a process of its own.  ``scene`` None: the world loads ``scene_path`` (None: the shipped
    household) and the objects are checked against the site's tables."""
    from breakfast_cli.perception.detector import load_detector
    from breakfast_cli.sessions.world_process import robot_apart

    house = scene if scene is not None else site.mind_scene() if site is not None else None
    items = check_placement(items, house, catalog) if house is not None else list(catalog.canonical(items))
    det = detector if detector is not None else load_detector(None, catalog)
    with robot_apart(robot, seed=seed, robot_seed=robot_seed, scene=scene, scene_path=scene_path, catalog=catalog,
                     camera_correction=camera_correction, site=site, start={"role": "dining"},
                     place_on_dining=items) as (_wp, site, mind):
        seen = look_at_placement(mind, site.mind_scene().dining, det)
    return SimTeach(items, unique_in_catalog_order([d.label for d in seen], catalog), seen)
