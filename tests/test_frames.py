"""The head camera's two output modes, and the depth noise's neighbour test."""

from __future__ import annotations

import numpy as np
import pytest

import pybullet  # noqa: E402,F401 - a dependency: imported, never skipped

from breakfast_cli.body.camera import FETCH_HEAD, FETCH_HEAD_QVGA, head_camera_pose, look_at, project
from breakfast_cli.world.camera import _neighbour_max_min, render_rgbd
from breakfast_cli.world.world import open_world  # noqa: E402


def test_neighbour_max_min_is_the_rolled_one():
    z = np.random.default_rng(0).uniform(0.2, 5.0, (37, 53))
    rolled = [np.roll(z, s, a) for a in (0, 1) for s in (-1, 1)]
    zmax, zmin = _neighbour_max_min(z)
    assert np.array_equal(zmax, np.maximum.reduce(rolled)) and np.array_equal(zmin, np.minimum.reduce(rolled))


def test_qvga_sees_what_vga_sees_at_half_the_pixels():
    with open_world(seed=0) as w:
        table = w.scene.tables["kitchen-1"]
        base = (*table.approach[:2], table.approach[2])
        milk, _ = w.object_pose("milk")
        pose = head_camera_pose(base, *look_at(base, milk, 0.3), 0.3)
        vga = render_rgbd(w.client, pose, seed=3, intrinsics=FETCH_HEAD, labels=True)
        qvga = render_rgbd(w.client, pose, seed=3, intrinsics=FETCH_HEAD_QVGA, labels=True)
    assert vga.rgb.shape == (480, 640, 3) and qvga.rgb.shape == (240, 320, 3) and qvga.depth.shape == (240, 320)
    assert FETCH_HEAD_QVGA.vfov_deg == pytest.approx(FETCH_HEAD.vfov_deg)
    # the milk falls on the same place of both images, and about a quarter of the pixels
    (u1, v1, _), = project(pose, FETCH_HEAD, [milk])
    (u2, v2, _), = project(pose, FETCH_HEAD_QVGA, [milk])
    assert u2 == pytest.approx((u1 + 0.5) / 2 - 0.5) and v2 == pytest.approx((v1 + 0.5) / 2 - 0.5)
    body = w.bodies["milk"]
    n1, n2 = int((vga.label_mask == body).sum()), int((qvga.label_mask == body).sum())
    assert n1 > 400 and 0.2 < n2 / n1 < 0.3
    # the depth agrees where both read (the VGA pixels at the QVGA pixel centres)
    d1 = vga.depth[1::2, 1::2]
    both = (d1 > 0) & (qvga.depth > 0)
    assert both.mean() > 0.5
    assert np.median(np.abs(d1[both] - qvga.depth[both])) < 0.01


def test_qvga_depth_keeps_the_native_disparity_quantum():
    """Depth at QVGA is the VGA disparity downscaled: its disparities fall on 1/8 of a VGA pixel."""
    with open_world(seed=0) as w:
        pose = head_camera_pose((0.5, 0.0, 0.0), 0.0, 0.6, 0.3)
        f = render_rgbd(w.client, pose, seed=1, intrinsics=FETCH_HEAD_QVGA)
    d = f.depth[f.depth > 0].astype(np.float64)
    disp_native = FETCH_HEAD.fx * 0.075 / d * 8.0  # in 1/8 VGA pixels
    assert np.median(np.abs(disp_native - np.round(disp_native))) < 0.01
