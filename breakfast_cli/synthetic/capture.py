"""`breakfast capture`: a table seen from its approach pose in a head sweep, rendered from the
world with the camera where it truly is, each view run through a detector and fused.

    result = observe_table(world, "dining", detector, seed=0)
    result.objects   # fused Detections (one per physical object), world positions
    result.views     # [(Frame, [Detection])] per head pose
"""

from __future__ import annotations

from breakfast_cli.body.camera import head_camera_pose
from breakfast_cli.perception.observe import Observation, fuse, table_views
from breakfast_cli.world.camera import render_rgbd


def observe_table(world, table_name: str, detector, seed: int = 0, n_views: int = 3) -> Observation:
    table = world.table(table_name)
    views = []
    for i, (base, pan, tilt, torso) in enumerate(table_views(table, n_views)):
        pose = head_camera_pose(base, pan, tilt, torso)
        frame = render_rgbd(world.client, pose, seed=seed * 7919 + i)
        dets = detector.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
        views.append((frame, dets))
    return Observation(table_name, fuse([d for _, d in views]), views)
