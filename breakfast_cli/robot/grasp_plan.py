"""A top-down grasp as geometry: where the fingers close, how deep, the wrist's turn, the
pre-grasp and lift poses, for an object the robot believes it sees.  No simulator here:
grasping.py executes these plans and clearance.py checks them against the obstacle map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from breakfast_cli.house.catalog import CatalogObject


PAD_BELOW_TCP = 0.025  # fingertips below the TCP
FINGER_CLEARANCE = 0.008  # fingertips stay this high above the table top
GRASP_DEPTH = 0.026  # TCP below the object's top (top < palm by ~1 cm)
PREGRASP_UP = 0.09  # pre-grasp / post-lift height above the grasp pose
LIFT_UP = 0.12


def _wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def _nearest_quarter(angle: float) -> float:
    """`angle` wrapped into [-pi/4, pi/4)."""
    return (angle + math.pi / 4) % (math.pi / 2) - math.pi / 4


@dataclass
class GraspPlan:
    psi: float  # gripper yaw about z (top-down)
    grasp: tuple  # TCP position at grasp
    pregrasp: tuple
    lift: tuple
    tcp_to_center: float  # perceived object centre z minus TCP z at the grasp (negative)
    width: float  # object's extent across the fingers (as believed)
    base_yaw: float = 0.0  # base heading when the grasp was planned
    opening: float | None = None  # m between the fingers at the pre-grasp (None: fully open)


def closing_width(obj: CatalogObject, phi_rel: float) -> float:
    """Object extent along a closing direction at angle phi_rel to the object's x axis."""
    sx, sy, _ = obj.size
    if obj.shape in ("cylinder", "hollow_cylinder", "sphere"):
        return min(sx, sy)
    return abs(sx * math.cos(phi_rel)) + abs(sy * math.sin(phi_rel))


def plan_grasp(obj: CatalogObject, xyz, yaw, table_z: float, base_yaw: float) -> GraspPlan:
    """Top-down grasp for a perceived object centre `xyz` (and yaw, None when unknown)."""
    x, y, zc = xyz
    sx, sy, sz = obj.size
    if obj.shape in ("cylinder", "hollow_cylinder", "sphere") or yaw is None:
        # round (or yaw unknown): close across the robot's lateral axis, wrist untwisted
        if yaw is None and obj.shape == "box" and abs(sx - sy) > 0.01:
            # assume it stands square to the table edge the robot faces (how things are set
            # down): its x axis along the robot's heading; close along the shorter side
            phi = base_yaw + (math.pi / 2 if sx > sy else 0.0)
        elif obj.shape == "sphere":
            # the depth camera's error is mostly along its line of sight (the robot's heading):
            # close along it, so the geared fingers centre the ball instead of squeezing it
            # off-centre, where a single contact point per pad lets it roll out
            phi = base_yaw
        else:
            phi = base_yaw + math.pi / 2
    elif obj.shape == "box" and abs(sx - sy) <= 0.01:
        # a square footprint: yaw is of its faces, modulo 90 degrees; close across the pair of
        # faces nearest the robot's lateral axis (the wrist then turns at most 45 degrees)
        phi = base_yaw + math.pi / 2 + _nearest_quarter(yaw - base_yaw - math.pi / 2)
    else:
        # estimated yaw is of the long horizontal axis; close across the short one
        phi = yaw + math.pi / 2
    psi = _wrap(phi - math.pi / 2)
    # keep the wrist near untwisted relative to the base (gripper symmetric: psi mod pi)
    while _wrap(psi - base_yaw) > math.pi / 2:
        psi -= math.pi
    while _wrap(psi - base_yaw) < -math.pi / 2:
        psi += math.pi
    top = zc + sz / 2
    if obj.shape == "sphere":
        z = zc
    else:
        z = top - min(GRASP_DEPTH, 0.6 * sz)
    z = max(z, table_z + FINGER_CLEARANCE + PAD_BELOW_TCP)
    z = min(z, top - 0.004)  # never grasp above the object
    grasp = (x, y, z)
    pre = (x, y, max(z, top + 0.015) + PREGRASP_UP)
    lift = (x, y, z + LIFT_UP)
    width = min(sx, sy) if obj.shape != "box" else min(sx, sy)
    return GraspPlan(psi, grasp, pre, lift, zc - z, width, base_yaw)
