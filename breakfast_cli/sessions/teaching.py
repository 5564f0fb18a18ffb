"""`teach --sim-place` with the robot's own eyes: both sides of one teaching look.

    seen = see_sim_placement(scene, catalog, ["milk", "cup"], seed=0)   # SimTeach
    seen = look_at_placement(world, detector, robot="realistic", seed=0, robot_seed=0,
                             camera_correction=None)     # fused Detections, map positions

The user has set the objects on the dining table (world side).  The robot stands at the
table's approach, is told where it stands (the realistic robot by hand, with a person's
error), lets its laser settle its belief, and looks at the table in a head sweep
(perception.observe.sweep_points) with its own head camera.  Each frame is
stamped with the camera pose the robot BELIEVES (its estimate, its head encoders with their
offsets, its camera mount with its error unless calibrated), so the learning error it
reports is what this robot would learn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from breakfast_cli.perception.teaching import unique_in_catalog_order, check_placement

SETTLE_S = 1.5  # standing still: the laser's no-motion updates pull the told pose in
HEAD_SETTLE_S = 0.3  # after each head move, before the frame (the head's backlash settles)


def look_at_placement(world, detector, robot: str = "realistic", seed: int = 0, robot_seed: int = 0,
                      camera_correction: dict | None = None):
    from breakfast_cli.perception.observe import TORSO, fuse, sweep_points
    from breakfast_cli.sessions.episode import robot_in

    table = world.table(world.scene.dining.name)
    with robot_in(world, robot, seed=seed, robot_seed=robot_seed, start=table.approach,
                  camera_correction=camera_correction) as (_body, _hw, _log, mind):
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
                      robot_seed: int = 0, camera_correction: dict | None = None) -> SimTeach:
    """The user places `items` on the dining table; the robot looks with its own camera
    (look_at_placement: from the pose it believes, its calibration error included)."""
    from breakfast_cli.perception.detector import load_detector
    from breakfast_cli.world.world import open_world

    items = check_placement(items, scene, catalog)
    det = detector if detector is not None else load_detector(None, catalog)
    with open_world(scene, catalog, seed=seed) as world:
        world.place_on_dining(items, np.random.default_rng(seed))
        seen = look_at_placement(world, det, robot=robot, seed=seed, robot_seed=robot_seed,
                                 camera_correction=camera_correction)
    return SimTeach(items, unique_in_catalog_order([d.label for d in seen], catalog), seen)
