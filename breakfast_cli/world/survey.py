"""Making a household's site as its owner would, and scoring a site's marks against the truth.

    site = survey_site(scene)            # map: the floor plan at 5 cm; tables marked by a person
    site_error(site, scene)              # {"map_source", "resolution", "tables": {...}} for the JSON
    python -m breakfast_cli.world.survey --household tidy OUT   # the shipped sites (sim_scenes/sites)

The map: until the robot has its own mapping run (a later issue), it is the household's floor
plan as the base laser's plane cuts it (walls and table legs, house.floor_map.floor_grid at the
laser's height), rasterised at 5 cm, the resolution of Fetch's navigation maps; it says so
(`source: floor plan`).

The tables: a person marks each one on that map as a rectangle (RViz-style clicks on a 5 cm
map), reads the height of its top off a tape measure, and clicks where the robot should stand.
A careful person's errors, one standard deviation, our own estimate (not a measured figure):
centre 0.03 m per axis and yaw 2 degrees (a rectangle clicked to within a cell or so), each
side's length 0.03 m, the height 0.02 m, and the work pose as a pose given by hand
(world/user.py: 0.05 m, 3 degrees).  The dining slots are given in the table's own frame, as
the user wants them, and what each table holds is named without positions.  The marks are
drawn from a fixed stream per household (the owner marks once), not per run.
"""

from __future__ import annotations

import math
import sys
import zlib
from pathlib import Path

import numpy as np

from breakfast_cli.house.site import FREE, OCCUPIED, MarkedTable, Site

RESOLUTION = 0.05
CENTRE_SIGMA, SIZE_SIGMA, HEIGHT_SIGMA, YAW_SIGMA = 0.03, 0.03, 0.02, math.radians(2.0)
MARKING_ERROR = {"centre_sigma_m": CENTRE_SIGMA, "size_sigma_m": SIZE_SIGMA, "height_sigma_m": HEIGHT_SIGMA,
                 "yaw_sigma_deg": 2.0, "work_pose_sigma": [0.05, 0.05, 3.0]}
MAP_SOURCE = "floor plan"


def survey_site(scene, marker_seed: int | None = None) -> Site:
    """The site an owner would make of this household (see the module's note)."""
    from breakfast_cli.house.floor_map import floor_grid
    from breakfast_cli.house.resources import household_label
    from breakfast_cli.world.laser import FETCH_LASER
    from breakfast_cli.world.user import BY_HAND_SIGMA

    occ, origin = floor_grid(scene, RESOLUTION, height=FETCH_LASER.mount_z)
    image = np.where(np.flipud(occ.T), OCCUPIED, FREE).astype(np.uint8)
    label = household_label(scene.source)
    seed = _marker_seed(scene.source, label) if marker_seed is None else int(marker_seed)
    rng = np.random.default_rng([seed, 0x517E])
    holds: dict[str, list[str]] = {}
    for item, place in scene.objects.items():
        holds.setdefault(place.table, []).append(item)
    tables = {}
    for t in scene.tables.values():
        dx, dy, dyaw = rng.normal(0.0, 1.0, 3) * (CENTRE_SIGMA, CENTRE_SIGMA, YAW_SIGMA)
        sx, sy, sh = rng.normal(0.0, 1.0, 3) * (SIZE_SIGMA, SIZE_SIGMA, HEIGHT_SIGMA)
        ax, ay, ayaw = rng.normal(0.0, 1.0, 3) * np.array(BY_HAND_SIGMA)
        tables[t.name] = MarkedTable(
            t.name, t.role, (t.center[0] + float(dx), t.center[1] + float(dy)),
            (t.size[0] + float(sx), t.size[1] + float(sy), t.size[2] + float(sh)), t.yaw + float(dyaw),
            (t.approach[0] + float(ax), t.approach[1] + float(ay), t.approach[2] + float(ayaw)),
            tuple(t.slots), tuple(holds.get(t.name, ())))
    dx, dy, dyaw = rng.normal(0.0, 1.0, 3) * np.array(BY_HAND_SIGMA)
    s = scene.robot_start
    dock = (s[0] + float(dx), s[1] + float(dy), s[2] + float(dyaw))
    return Site(image, RESOLUTION, (origin[0], origin[1], 0.0), tables, dock, f"survey:{label}", MAP_SOURCE,
                dict(MARKING_ERROR))


def _marker_seed(source, label: str) -> int:
    """The person's marking errors follow the household, not where its file lies: a shipped one's
    name, another scene file's contents (its path differs between a test's temporary directories,
    machines and users, and so did the marked tables and every setup after them)."""
    if label != str(source):
        return zlib.crc32(label.encode())
    try:
        return zlib.crc32(Path(source).read_bytes())
    except (OSError, TypeError, ValueError):
        return zlib.crc32(label.encode())


def survey_files(scene) -> dict[str, bytes]:
    """The surveyed site as its files' bytes (what a mind is handed when it has no site of its
    own: it reads them as it would read a directory, breakfast_cli.house.site.parse_site)."""
    from breakfast_cli.house.site import site_files

    return site_files(survey_site(scene))


def site_error(site: Site, scene) -> dict:
    """The robot block's "site": the map's source and resolution, and the marked tables' error
    against the truth (centre and near-edge offsets, yaw, height), over the tables both name."""
    centre, yaw, height = [], [], []
    for name, m in site.tables.items():
        t = scene.tables.get(name)
        if t is None:
            continue
        centre.append(math.hypot(m.center[0] - t.center[0], m.center[1] - t.center[1]))
        yaw.append(abs((m.yaw - t.yaw + math.pi) % (2 * math.pi) - math.pi))
        height.append(abs(m.size[2] - t.size[2]))
    r = lambda v: round(float(v), 4)  # noqa: E731
    stats = lambda v: {"mean": r(np.mean(v)), "max": r(max(v))} if v else {"mean": 0.0, "max": 0.0}  # noqa: E731
    return {"map_source": site.map_source, "resolution": site.resolution, "tables": len(centre),
            "tables_centre_error_m": stats(centre), "tables_yaw_error_deg": stats([math.degrees(v) for v in yaw]),
            "tables_height_error_m": stats(height)}


def main(argv=None) -> int:
    import argparse
    from pathlib import Path

    from breakfast_cli.house.catalog import load_catalog
    from breakfast_cli.house.household import households
    from breakfast_cli.house.scene import load_scene
    from breakfast_cli.house.site import write_site

    ap = argparse.ArgumentParser(description="write a shipped household's site (map and marked tables)")
    ap.add_argument("--household", default="tidy")
    ap.add_argument("out", type=Path)
    a = ap.parse_args(argv)
    scene = load_scene(households()[a.household], catalog=load_catalog())
    site = survey_site(scene)
    note = (f"The {a.household} household's site, made by: python -m breakfast_cli.world.survey "
            f"--household {a.household} OUT\nThe map is the floor plan at 5 cm (no mapping run yet); the tables "
            "are marked by a person with the\nerror stated under marking_error (breakfast_cli/world/survey.py).")
    write_site(site, a.out, note)
    print(site_error(site, scene))
    return 0


if __name__ == "__main__":
    sys.exit(main())
