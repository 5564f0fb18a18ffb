"""Benchmark: the head-camera calibration over many robots, and what it changes in a setup.

    .venv/bin/python bench/bench_calibration.py [--robot-seeds 0..9] [--poses 8] [--setups] [--json]

For each realistic robot (its flaws drawn from its robot seed), runs `breakfast calibrate
--sim`'s procedure in the tidy household and prints the believed camera's error before and
after (position mm, angle deg; mean over the command's test head poses, judged by the
simulator after the procedure), the corners found and the wall seconds.  With --setups, each
robot also lays one breakfast of four graspable objects twice with the same seed, without
and with its correction, and the robot block's localisation and camera errors, the
perceived-position error of each object and the PE count are printed side by side.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from _common import seeds  # noqa: E402

SETUP = ["milk", "cup", "cereal", "honey"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot-seeds", default="0..9")
    ap.add_argument("--poses", type=int, default=8)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--setups", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)

    from breakfast_cli.calibration_session import run_calibration
    from breakfast_cli.catalog import load_catalog
    from breakfast_cli.episode import default_detector, run_setup
    from breakfast_cli.scene import load_scene

    catalog = load_catalog()
    scene = load_scene(catalog=catalog)
    detect = default_detector(catalog) if args.setups else None
    rows = []
    for rs in seeds(args.robot_seeds):
        t0 = time.monotonic()
        rep = run_calibration(scene, catalog, robot_seed=rs, seed=args.seed, poses=args.poses)
        row = {"robot_seed": rs, "corners_found": rep.result.corners_found, "before": rep.before,
               "after": rep.after, "residuals": rep.result.residuals, "wall_seconds": time.monotonic() - t0}
        if args.setups:
            for name, corr in (("uncalibrated", None), ("calibrated", rep.result.correction)):
                r = run_setup(SETUP, seed=args.seed + rs, catalog=catalog, scene=scene, detect=detect, robot_seed=rs,
                              camera_correction=corr).to_json()
                errs = [o["perceived_error_m"] for o in r["objects"] if o["perceived_error_m"] is not None]
                row[name] = {"camera_error_m": r["robot"]["camera_error_m"],
                             "localisation_error_m": r["robot"]["localisation_error_m"]["mean"],
                             "camera_mount_error_m": r["robot"]["camera_mount_error_m"],
                             "perceived_error_m": statistics.mean(errs) if errs else None,
                             "pe": sum(o["pe"] for o in r["objects"]), "correct": r["correct"]}
        rows.append(row)
        if not args.json:
            b, a = rep.before, rep.after
            line = (f"robot {rs:2d}: corners in {row['corners_found']}/{args.poses} poses; position "
                    f"{b['position_mm']:5.2f} -> {a['position_mm']:4.2f} mm, angle {b['angle_deg']:.3f} -> "
                    f"{a['angle_deg']:.3f} deg; {row['wall_seconds']:.1f} wall s")
            if args.setups:
                u, c = row["uncalibrated"], row["calibrated"]
                mm = lambda v: "-" if v is None else f"{1000 * v:.1f}"  # noqa: E731
                line += (f"\n          setup: base {mm(u['localisation_error_m'])} -> {mm(c['localisation_error_m'])} mm, "
                         f"camera {mm(u['camera_error_m'])} -> {mm(c['camera_error_m'])} mm "
                         f"(mount {mm(u['camera_mount_error_m'])} -> {mm(c['camera_mount_error_m'])}), perceived "
                         f"{mm(u['perceived_error_m'])} -> {mm(c['perceived_error_m'])} mm, PE {u['pe']} -> {c['pe']}")
            print(line, flush=True)
    summary = {k: {m: statistics.mean(r[k][m] for r in rows) for m in ("position_mm", "angle_deg")}
               for k in ("before", "after")}
    summary["median_wall_seconds"] = statistics.median(r["wall_seconds"] for r in rows)
    if args.setups:
        for name in ("uncalibrated", "calibrated"):
            vals = [r[name] for r in rows]
            summary[name] = {m: statistics.mean(v[m] for v in vals if v[m] is not None)
                             for m in ("localisation_error_m", "camera_error_m", "camera_mount_error_m",
                                       "perceived_error_m")}
            summary[name]["pe"] = sum(v["pe"] for v in vals)
    if args.json:
        print(json.dumps({"rows": rows, "summary": summary}, indent=1))
        return 0
    b, a = summary["before"], summary["after"]
    print(f"mean over {len(rows)} robots: position {b['position_mm']:.2f} -> {a['position_mm']:.2f} mm, "
          f"angle {b['angle_deg']:.3f} -> {a['angle_deg']:.3f} deg; median {summary['median_wall_seconds']:.1f} "
          "wall s per calibration")
    if args.setups:
        u, c = summary["uncalibrated"], summary["calibrated"]
        print(f"setups: base {1000 * u['localisation_error_m']:.1f} -> {1000 * c['localisation_error_m']:.1f} mm, "
              f"camera {1000 * u['camera_error_m']:.1f} -> {1000 * c['camera_error_m']:.1f} mm, mount "
              f"{1000 * u['camera_mount_error_m']:.1f} -> {1000 * c['camera_mount_error_m']:.1f} mm, perceived "
              f"{1000 * u['perceived_error_m']:.1f} -> {1000 * c['perceived_error_m']:.1f} mm, "
              f"PE {u['pe']} -> {c['pe']} of {4 * len(rows)} objects")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
