"""Making a household's site as its owner would, and scoring a site's marks against the truth.

    site = survey_site(scene)            # map: the floor plan at 5 cm; tables marked by a person
    site_error(site, scene)              # {"map_source", "resolution", "tables": {...}} for the JSON
    python -m breakfast_cli.world.survey --household tidy OUT   # the shipped sites (sim_scenes/sites)

The map: the household's floor plan as the base laser's plane cuts it (walls and table legs,
house.floor_map.floor_grid at the laser's height), rasterised at 5 cm, the resolution of
Fetch's navigation maps; it says so (`source: floor plan`).  This is the map of a run that has
no site of its own; the shipped sites carry the robot's own map instead (`breakfast map --sim`,
sessions/mapping.py), with these tables marked on it (`--tables-only`).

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


def as_on_map(scene, site: Site):
    """The household as it lies on a map the robot made (its own mapping run, which started at
    the dock): where a person marking on that map sees each table and the dock.  The map's
    frame is the dock's pose, and the map sits on the truth only up to the rigid misfit its
    error report finds (world/map_error.py's alignment); the tables are moved by both, so the
    person's marks land where the map draws the tables, not where the world has them."""
    import dataclasses

    from breakfast_cli.world.map_error import map_error

    a = map_error(site.image, site.origin, site.resolution, scene, map_in_world=scene.robot_start)["alignment"]
    fit = (a["dx_m"], a["dy_m"], math.radians(a["rotation_deg"]))  # map (in the world) -> truth

    def inv(p):
        c, s = math.cos(p[2]), math.sin(p[2])
        return (-(c * p[0] + s * p[1]), s * p[0] - c * p[1], -p[2])

    def compose(a, b):
        c, s = math.cos(a[2]), math.sin(a[2])
        return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])

    to_map = compose(inv(scene.robot_start), inv(fit))  # a world pose -> the map's frame

    def moved(pose):
        x, y, t = compose(to_map, pose)
        return (x, y, t)

    tables = {}
    for name, t in scene.tables.items():
        cx, cy, yaw = moved((t.center[0], t.center[1], t.yaw))
        tables[name] = dataclasses.replace(t, center=(cx, cy), yaw=yaw, approach=moved(t.approach))
    return dataclasses.replace(scene, tables=tables, robot_start=moved(scene.robot_start))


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
    ap.add_argument("--tables-only", action="store_true",
                    help="write tables.yaml alone (the map beside it is the robot's own: breakfast map --sim)")
    ap.add_argument("out", type=Path)
    a = ap.parse_args(argv)
    scene = load_scene(households()[a.household], catalog=load_catalog())
    site = survey_site(scene)
    if a.tables_only:
        from breakfast_cli.base.outputs import write_file
        from breakfast_cli.house.site import parse_site, site_files

        # the person marks on the robot's own map: where it draws the tables (as_on_map)
        if not (a.out / "map.yaml").is_file():
            raise SystemExit(f"{a.out}: --tables-only marks a map made first (breakfast map --sim --out {a.out})")
        files = {"map.yaml": (a.out / "map.yaml").read_bytes(), "map.pgm": (a.out / "map.pgm").read_bytes(),
                 "tables.yaml": site_files(site)["tables.yaml"]}
        on_map = parse_site(files, a.out)
        if on_map.map_source == MAP_SOURCE:
            raise SystemExit(f"{a.out}: its map is the floor plan; --tables-only marks the robot's own map")
        site = survey_site(as_on_map(scene, on_map))
        note = (f"The {a.household} household's tables, marked by: python -m breakfast_cli.world.survey "
                f"--household {a.household} --tables-only OUT\non the robot's own map (breakfast map --sim), where "
                "that map draws them; the person's error is\nstated under marking_error "
                "(breakfast_cli/world/survey.py).")
        a.out.mkdir(parents=True, exist_ok=True)
        write_file(a.out / "tables.yaml", site_files(site, note)["tables.yaml"])
    else:
        note = (f"The {a.household} household's site, made by: python -m breakfast_cli.world.survey "
                f"--household {a.household} OUT\nThe map is the floor plan at 5 cm; the tables "
                "are marked by a person with the\nerror stated under marking_error (breakfast_cli/world/survey.py).")
        write_site(site, a.out, note)
    print(site_error(site, scene))
    return 0


if __name__ == "__main__":
    sys.exit(main())
