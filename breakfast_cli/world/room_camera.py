"""A fixed camera in the room's ceiling corner for videos of a run (world side, recording only).

    pose, intrinsics = room_camera(scene)            # framed on the scene's tables
    rgb = render_room(client, pose, intrinsics)      # HxWx3 uint8, fixed light, no noise

It looks from above the room's south wall towards the tables, tilted down, and its field of
view is fitted so that every table (top and legs) and the robot's start are in the frame.
Rendering with getCameraImage reads the bodies' poses and steps nothing: a run recorded
with it ends exactly as one without.
"""

from __future__ import annotations

import math

import numpy as np

from breakfast_cli.body.camera import CameraPose, Intrinsics, project

ROOM_SIZE = (320, 240)  # the video's frame
# A fixed light from above, behind the camera.  Every light setting is passed on each call:
# TinyRenderer keeps the last call's settings for the ones left out (the head camera's
# seeded lighting would leak into the room view).
ROOM_LIGHT = dict(lightDirection=[0.3, -0.4, 0.9], lightColor=[1.0, 1.0, 1.0], lightDistance=5.0,
                  lightAmbientCoeff=0.6, lightDiffuseCoeff=0.5, lightSpecularCoeff=0.1, shadow=0)
MARGIN = 1.08  # the fitted field of view leaves this much room around the tables


def _points_of_interest(scene) -> np.ndarray:
    pts = []
    for t in scene.tables.values():
        hx, hy, top = t.size[0] / 2, t.size[1] / 2, t.size[2]
        for sx in (-hx, hx):
            for sy in (-hy, hy):
                x, y = t.to_world((sx, sy))
                pts += [(x, y, 0.0), (x, y, top + 0.25)]  # legs on the floor, tall objects on top
    x, y, _ = scene.robot_start
    pts += [(x, y, 0.0), (x, y, 1.4)]
    return np.array(pts, float)


def room_camera(scene, size=ROOM_SIZE) -> tuple[CameraPose, Intrinsics]:
    """The camera's pose and intrinsics, fitted to the scene (the same for every run of it)."""
    pts = _points_of_interest(scene)
    rx, ry = scene.room
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    cx = (lo[0] + hi[0]) / 2
    # just inside the south wall, high above the floor (the walls are 2.4 m: nothing hides behind them)
    eye = np.array([cx, max(-ry / 2 + 0.15, lo[1] - 1.0), max(hi[0] - lo[0], hi[1] - lo[1]) + 1.0])
    target = np.array([cx, (lo[1] + hi[1]) / 2 + 0.06 * (hi[1] - lo[1]), 0.3])
    pose = CameraPose.from_eye_forward_up(eye, target - eye, (0.0, 0.0, 1.0))
    w, h = size
    unit = Intrinsics(w, h, fx=1.0, fy=1.0)  # focal 1 px: pixel offsets are tangents
    uvz = project(pose, unit, pts)
    tan_x = np.max(np.abs(uvz[:, 0] - unit.cx))
    tan_y = np.max(np.abs(uvz[:, 1] - unit.cy))
    f = min((w / 2) / tan_x, (h / 2) / tan_y) / MARGIN
    return pose, Intrinsics(w, h, fx=f, fy=f)


def render_room(client_id: int, pose: CameraPose, intrinsics: Intrinsics) -> np.ndarray:
    """One colour frame from the room camera (TinyRenderer, no shadows: a third of the time)."""
    import pybullet as p

    from breakfast_cli.world.camera import projection_matrix, view_matrix

    _, _, rgba, _, _ = p.getCameraImage(
        intrinsics.width, intrinsics.height, view_matrix(pose), projection_matrix(intrinsics),
        **ROOM_LIGHT, renderer=p.ER_TINY_RENDERER,
        flags=p.ER_NO_SEGMENTATION_MASK, physicsClientId=client_id)
    return np.asarray(rgba, dtype=np.uint8).reshape(intrinsics.height, intrinsics.width, 4)[:, :, :3].copy()
