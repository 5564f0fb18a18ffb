"""The robot's own mapping run: a person drives it round the empty house, the robot maps it.

    run = run_mapping(scene, catalog, seed=0, robot_seed=0)
    run.result        # robot.slam.SlamResult: the map_server image, origin, resolution, keyframes
    run.error         # world.map_error: the map against the true floor plan (world side)
    run.to_json()
    map_files(run, command) -> {"map.pgm": ..., "map.yaml": ...}   # map_server's pair

The two sides meet only through the record (world/mapping_drive.py's MappingBag): the robot's
SLAM (robot/slam.py) is handed its odometry and scans and nothing else; the true poses beside
them go to the error report.  CPU seconds are counted apart for the drive (physics, the laser's
rays) and for the mapping.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

MAP_SOURCE = "mapping run"


@dataclass
class MappingRun:
    result: object
    error: dict
    trajectory: dict
    drive: dict
    cpu_seconds: dict
    household: str
    seed: int
    robot_seed: int

    def to_json(self) -> dict:
        s = self.result.stats
        return {"household": self.household, "seed": self.seed, "robot_seed": self.robot_seed,
                "map": {"resolution": self.result.resolution, "origin": list(self.result.origin),
                        "size_cells": [int(self.result.image.shape[1]), int(self.result.image.shape[0])],
                        "source": MAP_SOURCE},
                "drive": self.drive,
                "slam": {k: s[k] for k in ("scans", "keyframes", "matched", "odometry_edges", "loop_candidates",
                                           "loop_closures")},
                "error": self.error, "trajectory_error": self.trajectory,
                "timing": {"cpu_seconds": self.cpu_seconds}}


def route_legs(scene) -> list:
    """The person's covering route (world/mapping_drive.py), for a progress bar's length."""
    from breakfast_cli.world.mapping_drive import covering_route, empty_house

    return covering_route(empty_house(scene))


def run_mapping(scene, catalog, seed: int = 0, robot_seed: int = 0, route=None, tick=None) -> MappingRun:
    """`route`: route_legs(scene) (default); `tick(description)` after each leg driven and after
    the mapping (a progress bar: len(route) calls in all)."""
    from breakfast_cli.house.resources import household_label
    from breakfast_cli.robot.slam import _libraries, build_map
    from breakfast_cli.body.sensors import FETCH_LASER
    from breakfast_cli.world.map_error import map_error, trajectory_error
    from breakfast_cli.world.mapping_drive import drive_mapping_run

    _libraries()  # the extra's absence is said before the drive, not after it
    c0 = time.process_time()
    legs = (lambda k, n: tick(f"driving, leg {k} of {n}")) if tick is not None else None
    bag = drive_mapping_run(scene, catalog, seed=seed, robot_seed=robot_seed, route=route, progress=legs)
    c1 = time.process_time()
    result = build_map(bag.odometry, bag.scans, FETCH_LASER)  # the robot's side: its own record only
    if tick is not None:
        tick("mapped")
    c2 = time.process_time()
    start = scene.robot_start  # where the map frame truly is: the dock the run started from
    error = map_error(result.image, result.origin, result.resolution, scene, map_in_world=start)
    error["laser_range_bias_m"] = round(bag.laser_range_bias_m, 4)
    trajectory = trajectory_error(result.poses, [bag.truth[k] for k in result.keyframes], map_in_world=start)
    drive = {"sim_seconds": bag.sim_seconds, "distance_m": bag.distance_m, "scans": len(bag.scans)}
    cpu = {"drive": round(c1 - c0, 2), "mapping": round(c2 - c1, 2)}
    return MappingRun(result, error, trajectory, drive, cpu, household_label(scene.source), int(seed), int(robot_seed))


def map_files(run: MappingRun, command: str) -> dict[str, bytes]:
    """map_server's pair (map.pgm, map.yaml), the YAML headed by the command that made it."""
    import yaml

    from breakfast_cli.house.site import _pgm_bytes

    r = run.result
    meta = {"image": "map.pgm", "resolution": r.resolution, "origin": list(r.origin), "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196, "source": MAP_SOURCE}
    head = f"# The {run.household} household's map from the robot's own mapping run, made by:\n#   {command}\n"
    return {"map.pgm": _pgm_bytes(r.image), "map.yaml": (head + yaml.safe_dump(meta, sort_keys=False)).encode()}
