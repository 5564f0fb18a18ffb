"""A square-footprint box (milk, juice) is grasped across the faces the robot sees, not
across whatever the robot's heading happens to be."""

import math

import numpy as np
import pytest

from breakfast_cli.house.catalog import load_catalog
from breakfast_cli.robot.grasp_plan import plan_grasp
from breakfast_cli.robot.grasping import estimate_square_yaw


def _top_face(yaw: float, side: float = 0.07, n: int = 400, noise: float = 0.002, seed: int = 0):
    rng = np.random.default_rng(seed)
    uv = rng.uniform(-side / 2, side / 2, (n, 2))
    c, s = math.cos(yaw), math.sin(yaw)
    xy = uv @ np.array([[c, s], [-s, c]]) + rng.normal(0, noise, (n, 2)) + (1.0, 2.0)
    z = 0.95 + rng.normal(0, 0.001, n)
    return np.column_stack([xy, z])


def _mod90_gap(a: float, b: float) -> float:
    d = (a - b) % (math.pi / 2)
    return min(d, math.pi / 2 - d)


@pytest.mark.parametrize("yaw", [0.0, 0.2, -0.35, 0.78, 1.3, 2.9])
def test_square_yaw_found_modulo_90_degrees(yaw):
    est = estimate_square_yaw(_top_face(yaw, seed=int(abs(yaw) * 100)))
    assert est is not None and 0.0 <= est < math.pi / 2
    assert _mod90_gap(est, yaw) < math.radians(4)


def test_too_few_points_is_unknown():
    assert estimate_square_yaw(_top_face(0.3, n=10)) is None


@pytest.mark.parametrize("box_yaw", [0.0, 0.3, -0.3, 0.7, -0.7])
@pytest.mark.parametrize("base_yaw", [0.0, 1.2, -2.5])
def test_square_box_closed_across_its_faces_with_the_wrist_turned_at_most_45_degrees(box_yaw, base_yaw):
    milk = load_catalog().get("milk")
    g = plan_grasp(milk, (1.0, 2.0, 0.85), box_yaw % (math.pi / 2), 0.75, base_yaw)
    # the fingers close along the gripper's y axis, at psi + pi/2: normal to a pair of faces
    close = g.psi + math.pi / 2
    assert _mod90_gap(close, box_yaw) < 1e-9
    turn = (g.psi - base_yaw + math.pi / 2) % math.pi - math.pi / 2
    assert abs(turn) <= math.pi / 4 + 1e-9
