"""Score the robot's report against the world's truth, after the fact (never fed back).

    result = score(report, truth_log, world, robot_info)   # -> SetupResult (with "contacts":
                                                           # world/contacts.py)

Per graspable object:
  PE  the perceived position a pick used was off the true one (at that frame, both taken
      relative to the base: the believed base for the belief, the true base for the truth) by
      more than PE_TOL_XY horizontally or PE_TOL_Z vertically (2 cm: the slack between an open
      gripper and a 7 cm object is 2 cm a side), or the object was never detected;
  GE  the object was between the finger pads when they closed (BOTH pads touching it), and
      then was not in the hand (both pads on it) when the robot came to release it: it slipped
      on lifting or dropped on the way.  A finger landing on top of a mis-perceived object is
      a PE (and an ME), not a GE;
  ME  it did not end upright (tilt < UPRIGHT_TOL; a sphere has no up) within SLOT_TOL (5 cm) of
      its slot on the dining table, for any reason.
Also per object: `mistaken_for`, a look-alike (breakfast_cli.house.catalog.Catalog.lookalikes)
whose true place a pick's perceived position was nearer than the object's own, within
MISTAKE_RADIUS, or "unknown look-alike" when that was a distractor (no catalog object);
beside it the robot's own account: `believed_delivered` (its camera's check of the set-down
passed, or it asked the user), `believed_mistaken_for` (what it believes it took instead) and
`noticed` (what it saw along the way); `silent` marks an object not delivered that the robot
believes delivered (the worst failure for a study: nothing in its report says so); and per setup `contacts` (breakfast_cli.world.contacts): what the robot's
links touched that they must not, and what was knocked over or moved.
An object the robot cannot grasp is delivered when the user was asked to bring it (the
executor always asks; an agent driving breakfast_cli.env may not, and then it is an ME).
With recovery, an object counts each kind of error once if any attempt made it.  A breakfast
is correct when every graspable object is delivered (no ME).

The robot's beliefs are scored too: the localisation error |estimated - true| base position
at every look and place, and the believed camera's position error at the looks, in the map
(camera_error_m: the localisation error and the camera mount's together) and relative to the
base (camera_mount_error_m: the believed camera in the believed base against the true camera
in the true base, the mount's error alone, which a calibration removes).
"""

from __future__ import annotations

import math
import numpy as np

from breakfast_cli.port.outcome import ObjectOutcome, SetupResult  # noqa: F401 - the scorer's result types

PE_TOL_XY = 0.02
PE_TOL_Z = 0.02
SLOT_TOL = 0.05
UPRIGHT_TOL = math.radians(15)
UNKNOWN_LOOKALIKE = "unknown look-alike"  # mistaken_for when what it took was no catalog object
MISTAKE_RADIUS = 0.04  # m: a pick's perceived position this near a look-alike (and nearer it) took one for the other


def _in_base_frame(pt, base):
    c, s = math.cos(base[2]), math.sin(base[2])
    dx, dy = pt[0] - base[0], pt[1] - base[1]
    return (c * dx + s * dy, -s * dx + c * dy, pt[2])


def _perception_error(truth: dict, believed_base, item: str, perceived) -> tuple[float, bool]:
    """Perceived against true position, each relative to the base: the believed base for the
    belief, the true base for the truth.  A localisation error the robot carries equally into
    what it sees and where it reaches does not move its hand off the object; this is the
    error that does."""
    t = _in_base_frame(truth["objects"][item][0], truth["base"])
    q = _in_base_frame(perceived, believed_base)
    xy = math.hypot(q[0] - t[0], q[1] - t[1])
    return math.dist(q, t), xy > PE_TOL_XY or abs(q[2] - t[2]) > PE_TOL_Z


def _both_pads(truth: dict | None, item: str) -> bool:
    return truth is not None and all(truth["pads"].get(item, (False, False)))


def score_object(a, log, world, believed: dict) -> ObjectOutcome:
    import pybullet as p

    if a.user_fetch:
        return ObjectOutcome(a.item, True, user_fetch=True, reason=a.failed, believed_delivered=True)
    if not a.graspable:  # the user was never asked to bring it (an agent's choice: breakfast_cli.env)
        return ObjectOutcome(a.item, False, me=True, reason=a.failed or "the user was not asked to bring it")
    frames = [t.frame for t in a.tries if t.frame is not None] or ([a.frame] if a.frame is not None else [])
    perceived = [t.perceived for t in a.tries if t.frame is not None] or ([a.perceived] if a.frame is not None else [])
    pe, first_err = not frames, None
    for k, (f, pos) in enumerate(zip(frames, perceived)):
        tag = f"frame:{f}"
        err, off = _perception_error(log[tag], believed[tag], a.item, pos)
        pe = pe or off
        if k == 0:
            first_err = err
    mistaken = None
    lookalikes = world.catalog.lookalikes(a.item)
    for f, pos in zip(frames, perceived):
        tag = f"frame:{f}"
        q = _in_base_frame(pos, believed[tag])
        near = {}
        for name in [a.item] + lookalikes:
            if name in log[tag]["objects"]:
                t = _in_base_frame(log[tag]["objects"][name][0], log[tag]["base"])
                near[name] = math.hypot(q[0] - t[0], q[1] - t[1])
        for name, xyz in log[tag].get("distractors", {}).items():
            t = _in_base_frame(xyz, log[tag]["base"])
            near[UNKNOWN_LOOKALIKE] = min(near.get(UNKNOWN_LOOKALIKE, math.inf), math.hypot(q[0] - t[0], q[1] - t[1]))
        best = min(near, key=near.get) if near else a.item
        if best != a.item and near[best] < MISTAKE_RADIUS:
            mistaken = best
    ge = any(_both_pads(log.get(t.closed_tag), a.item) and not _both_pads(log.get(t.release_tag), a.item)
             for t in a.tries)
    dining = world.scene.dining
    err, upright, at_slot = None, False, False
    if a.slot is not None:
        sx, sy = dining.to_world(dining.slots[a.slot])
        (x, y, z), q = world.object_pose(a.item)
        err = math.hypot(x - sx, y - sy)
        m = np.array(p.getMatrixFromQuaternion(q)).reshape(3, 3)
        obj = world.catalog.get(a.item)
        upright = obj.shape == "sphere" or math.acos(max(-1.0, min(1.0, m[2, 2]))) < UPRIGHT_TOL
        at_slot = world.on_table(a.item) == dining.name and err < SLOT_TOL
    delivered = at_slot and upright
    return ObjectOutcome(a.item, delivered, pe=pe, me=not delivered, ge=ge, pose_error_m=err, reason=a.failed,
                         attempts=a.attempts, perceived_error_m=first_err, recoveries=list(a.recoveries),
                         views=int(getattr(a, "views", 0)), grasp=_grasp_doc(a), mistaken_for=mistaken,
                         believed_delivered=bool(getattr(a, "believed_delivered", False)),
                         believed_mistaken_for=getattr(a, "believed_mistaken_for", None),
                         noticed=list(getattr(a, "noticed", [])),
                         silent=not delivered and bool(getattr(a, "believed_delivered", False)))


def _grasp_doc(a) -> dict | None:
    axis = getattr(a, "grasp_axis", None)
    return None if axis is None else {"axis": axis, "approach": getattr(a, "grasp_approach", None) or "top"}


def belief_errors(report, log) -> dict:
    """Localisation error at every look and place; the believed camera's error at the looks."""
    loc, cam, mount = [], [], []
    for c in report.checks:
        truth = log.get(c["tag"])
        if truth is None:
            continue
        loc.append(math.hypot(c["base"][0] - truth["base"][0], c["base"][1] - truth["base"][1]))
        if c["kind"] == "look" and c["eye"] is not None:
            cam.append(math.dist(c["eye"], truth["camera_eye"]))
            mount.append(math.dist(_in_base_frame(c["eye"], c["base"]), _in_base_frame(truth["camera_eye"], truth["base"])))
    r = lambda v: round(float(v), 4)  # noqa: E731
    return {"localisation_error_m": {"mean": r(np.mean(loc)) if loc else 0.0, "max": r(max(loc)) if loc else 0.0},
            "camera_error_m": r(np.mean(cam)) if cam else 0.0,
            "camera_mount_error_m": r(np.mean(mount)) if mount else 0.0}


def score(report, log, world, robot_info: dict) -> SetupResult:
    believed = {c["tag"]: c["base"] for c in report.checks}
    outcomes = [score_object(a, log, world, believed) for a in report.objects]
    robot = {**robot_info, **belief_errors(report, log)}
    contacts = log.contacts.summary([a.item for a in report.objects]) if hasattr(log, "contacts") else None
    return SetupResult(all(o.delivered for o in outcomes if not o.user_fetch), outcomes, report.sim_seconds,
                       report.wall_seconds, list(report.log), robot, contacts=contacts)
