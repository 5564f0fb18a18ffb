"""Plain data (poses, frames, scans, detections) as Foxglove SDK messages.

Every function takes simulated seconds ``t`` and plain values and returns a message of the
SDK's schemas (foxglove.messages); nothing here holds state or touches the world.  Poses are
(x, y, yaw) on the floor or 4x4 homogeneous matrices; rotations go out as quaternions.
Image frames follow OpenCV's and ROS's optical convention (x right, y down, z forward).
"""

from __future__ import annotations

import math

import numpy as np
from foxglove import messages as fm

NS = 1_000_000_000


def nanos(t: float) -> int:
    return int(round(float(t) * NS))


def stamp(t: float) -> fm.Timestamp:
    n = nanos(t)
    return fm.Timestamp(sec=n // NS, nsec=n % NS)


# -- geometry -----------------------------------------------------------------------------
def planar(pose) -> np.ndarray:
    """(x, y, yaw) on the floor as a 4x4 matrix."""
    x, y, yaw = (float(v) for v in pose)
    c, s = math.cos(yaw), math.sin(yaw)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[:2, 3] = (x, y)
    return m


def rigid(R, t) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = np.asarray(R, float)
    m[:3, 3] = np.asarray(t, float)
    return m


def inverse(m: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -m[:3, :3].T @ m[:3, 3]
    return out


def quaternion(R) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (Shepperd's method: stable for every rotation)."""
    R = np.asarray(R, float)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w, x, y, z = (R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w, x, y, z = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w, x, y, z = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s
    return (x, y, z, w)


def pose(m: np.ndarray) -> fm.Pose:
    x, y, z, w = quaternion(m[:3, :3])
    return fm.Pose(position=fm.Vector3(x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3])),
                   orientation=fm.Quaternion(x=x, y=y, z=z, w=w))


def pose_xyzq(position, quat) -> fm.Pose:
    """A pose from a position and an (x, y, z, w) quaternion (PyBullet's order)."""
    return fm.Pose(position=fm.Vector3(x=float(position[0]), y=float(position[1]), z=float(position[2])),
                   orientation=fm.Quaternion(x=float(quat[0]), y=float(quat[1]), z=float(quat[2]), w=float(quat[3])))


def transform(t: float, parent: str, child: str, m: np.ndarray) -> fm.FrameTransform:
    x, y, z, w = quaternion(m[:3, :3])
    return fm.FrameTransform(timestamp=stamp(t), parent_frame_id=parent, child_frame_id=child,
                             translation=fm.Vector3(x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3])),
                             rotation=fm.Quaternion(x=x, y=y, z=z, w=w))


def transforms(items) -> fm.FrameTransforms:
    return fm.FrameTransforms(transforms=list(items))


def pose_in_frame(t: float, frame_id: str, m: np.ndarray) -> fm.PoseInFrame:
    return fm.PoseInFrame(timestamp=stamp(t), frame_id=frame_id, pose=pose(m))


def poses_in_frame(t: float, frame_id: str, planar_poses) -> fm.PosesInFrame:
    """Floor poses (n x 3: x, y, yaw), e.g. a particle cloud; yaw about z straight to a quaternion."""
    p = np.asarray(planar_poses, float).reshape(-1, 3)
    sz, cw = np.sin(p[:, 2] / 2).tolist(), np.cos(p[:, 2] / 2).tolist()
    Pose, Vec, Quat = fm.Pose, fm.Vector3, fm.Quaternion
    poses = [Pose(position=Vec(x=x, y=y, z=0.0), orientation=Quat(x=0.0, y=0.0, z=z, w=w))
             for x, y, z, w in zip(p[:, 0].tolist(), p[:, 1].tolist(), sz, cw)]
    return fm.PosesInFrame(timestamp=stamp(t), frame_id=frame_id, poses=poses)


# -- sensors --------------------------------------------------------------------------------
def compressed_image(t: float, frame_id: str, rgb: np.ndarray, quality: int = 90) -> fm.CompressedImage:
    import cv2

    ok, buf = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return fm.CompressedImage(timestamp=stamp(t), frame_id=frame_id, data=buf.tobytes(), format="jpeg")


def depth_image(t: float, frame_id: str, depth_mm: np.ndarray) -> fm.RawImage:
    """Depth as a Kinect-class driver's depth_registered/image_raw: 16-bit millimetres, 0 = no reading."""
    d = np.ascontiguousarray(depth_mm, dtype="<u2")
    h, w = d.shape
    return fm.RawImage(timestamp=stamp(t), frame_id=frame_id, width=w, height=h, encoding="16UC1", step=2 * w,
                       data=d.tobytes())


def camera_calibration(t: float, frame_id: str, intrinsics: dict) -> fm.CameraCalibration:
    """A pinhole camera without distortion (the simulated head camera's): K, identity R, P."""
    fx, fy, cx, cy = (float(intrinsics[k]) for k in ("fx", "fy", "cx", "cy"))
    return fm.CameraCalibration(timestamp=stamp(t), frame_id=frame_id, width=int(intrinsics["width"]),
                                height=int(intrinsics["height"]), distortion_model="plumb_bob", D=[0.0] * 5,
                                K=[fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0], R=[1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
                                P=[fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0])


def laser_scan(t: float, frame_id: str, ranges, spec) -> fm.LaserScan:
    """A planar scan from a laser of that datasheet (sensors_spec.LaserSpec) mounted on ``frame_id``
    (the base): its beams evenly from -fov/2 to +fov/2, counter-clockwise.  "No return" (the
    laser reports its max range) goes out as +inf, as ROS's REP 117 has it."""
    half = math.radians(spec.fov_deg) / 2
    origin = np.eye(4)
    origin[0, 3], origin[2, 3] = float(spec.mount_x), float(spec.mount_z)
    r = np.asarray(ranges, float)
    r = np.where(r >= spec.max_range, np.inf, r)
    return fm.LaserScan(timestamp=stamp(t), frame_id=frame_id, pose=pose(origin), start_angle=-half, end_angle=half,
                        ranges=r.tolist())


def point_cloud(t: float, frame_id: str, points) -> fm.PointCloud:
    """N x 3 points (x, y, z float32, little-endian, 12 bytes each) in ``frame_id``."""
    xyz = np.ascontiguousarray(np.asarray(points, dtype="<f4").reshape(-1, 3))
    f32 = fm.PackedElementFieldNumericType.Float32
    fields = [fm.PackedElementField(name=n, offset=4 * i, type=f32) for i, n in enumerate("xyz")]
    return fm.PointCloud(timestamp=stamp(t), frame_id=frame_id, pose=pose(np.eye(4)), point_stride=12,
                         fields=fields, data=xyz.tobytes())


def odometry(t: float, odom_pose) -> fm.Odometry:
    return fm.Odometry(timestamp=stamp(t), frame_id="odom", body_frame_id="base_link", pose=pose(planar(odom_pose)))


def joint_states(t: float, positions: dict) -> fm.JointStates:
    return fm.JointStates(timestamp=stamp(t),
                          joints=[fm.JointState(name=str(n), position=float(v)) for n, v in sorted(positions.items())])


def command(t: float, kind: str, data) -> fm.JointStates:
    """A command the mind sent, as JointStates: "joints" {name: target} as positions; "base" as the
    velocities of "linear_x" (m/s) and "angular_z" (rad/s); "gripper" as "gripper" with the opening
    asked for as its position (NaN: relaxed) and the max effort (N) as its effort."""
    if kind == "joints":
        joints = [fm.JointState(name=str(n), position=float(v)) for n, v in sorted(data.items())]
    elif kind == "base":
        joints = [fm.JointState(name="linear_x", velocity=float(data["linear"])),
                  fm.JointState(name="angular_z", velocity=float(data["angular"]))]
    else:
        opening = float("nan") if data["opening"] is None else float(data["opening"])
        joints = [fm.JointState(name="gripper", position=opening, effort=float(data["effort"]))]
    return fm.JointStates(timestamp=stamp(t), joints=joints)


def log(t: float, text: str, name: str) -> fm.Log:
    return fm.Log(timestamp=stamp(t), level=fm.LogLevel.Info, message=str(text), name=name)


# -- what the robot saw and believes ---------------------------------------------------------
def colour(rgb, alpha: float = 1.0) -> fm.Color:
    return fm.Color(r=float(rgb[0]), g=float(rgb[1]), b=float(rgb[2]), a=float(alpha))


def image_annotations(t: float, detections) -> fm.ImageAnnotations:
    """Each detection's box (x, y, w, h in pixels) as a closed outline and its class and score as text."""
    points, texts = [], []
    for d in detections:
        x, y, w, h = (float(v) for v in d["box"])
        hue = colour((0.1, 0.9, 0.2)) if d.get("position") is not None else colour((0.95, 0.6, 0.1))
        points.append(fm.PointsAnnotation(
            timestamp=stamp(t), type=fm.PointsAnnotationType.LineLoop, thickness=2.0, outline_color=hue,
            points=[fm.Point2(x=x, y=y), fm.Point2(x=x + w, y=y), fm.Point2(x=x + w, y=y + h), fm.Point2(x=x, y=y + h)]))
        texts.append(fm.TextAnnotation(timestamp=stamp(t), position=fm.Point2(x=x, y=max(y - 2.0, 0.0)),
                                       text=f"{d['label']} {float(d['score']):.2f}", font_size=12.0,
                                       text_color=colour((1, 1, 1)), background_color=colour((0, 0, 0), 0.6)))
    return fm.ImageAnnotations(timestamp=stamp(t), points=points, texts=texts)


def object_entity(t: float, entity_id: str, shape: str, size, m: np.ndarray, rgba, label: str | None = None
                  ) -> fm.SceneEntity:
    """One catalog object as a box, cylinder or sphere of its size at pose ``m`` (map frame)."""
    sx, sy, sz = (float(v) for v in size)
    prim = dict(pose=pose(m), size=fm.Vector3(x=sx, y=sy, z=sz), color=colour(rgba[:3], rgba[3]))
    kind = {"box": "cubes", "cylinder": "cylinders", "sphere": "spheres"}.get(shape, "cubes")
    make = {"cubes": fm.CubePrimitive, "cylinders": lambda **k: fm.CylinderPrimitive(bottom_scale=1.0, top_scale=1.0, **k),
            "spheres": fm.SpherePrimitive}[kind]
    above = m.copy()
    above[2, 3] += sz / 2 + 0.03
    texts = [fm.TextPrimitive(pose=pose(above), billboard=True, font_size=12.0, scale_invariant=True,
                              color=colour((1, 1, 1)), text=label)] if label else []
    return fm.SceneEntity(timestamp=stamp(t), frame_id="map", id=entity_id, **{kind: [make(**prim)]}, texts=texts)


def boxes_entity(t: float, entity_id: str, boxes, rgba) -> fm.SceneEntity:
    """Static boxes (furniture, walls): [(half extents, 4x4 pose in the map)]."""
    cubes = [fm.CubePrimitive(pose=pose(m), size=fm.Vector3(x=2 * h[0], y=2 * h[1], z=2 * h[2]),
                              color=colour(rgba[:3], rgba[3])) for h, m in boxes]
    return fm.SceneEntity(timestamp=stamp(t), frame_id="map", id=entity_id, cubes=cubes)


def scene_update(entities) -> fm.SceneUpdate:
    return fm.SceneUpdate(entities=list(entities))
