"""An MCAP recording of a run, written on the world's side: what the robot sensed and believed,
beside what was true, for Foxglove.

    rec = McapRecorder(Path("run.mcap"), labels={"items": "milk,cup"})
    result = run_setup(items, ..., observers=[rec])     # sessions/episode.py feeds it, then rec.finish()
    info = rec.close(result.to_json())    # outcome into the metadata, file renamed into place:
                                          # {"path", "format", "bytes", "messages", "topics"}
    rec.discard()                         # instead, after a failed run: no file left

It is an observer (sessions/episode.py): it is handed the robot's camera frames, laser scans, odometry
and joint readings as the Hardware produces them, and what the robot's mind publishes (its
narration, its pose belief and particles, its believed camera, its detections, the object
poses it estimated, the belief it acted on at each look and place).  It returns nothing to
anyone and steps no physics, so a recorded run ends exactly as an unrecorded one.  Truth
(the world's own poses) is read at the same moments and written only under /truth/.

Topics (Fetch's names where Fetch has them), all stamped in simulated time:

    /head_camera/rgb/image_raw/compressed   CompressedImage (JPEG)   every frame the robot took
    /head_camera/depth_registered/image_raw RawImage (16UC1 mm)      every frame
    /head_camera/rgb/camera_info            CameraCalibration        the intrinsics it believes
    /head_camera/rgb/detections             ImageAnnotations         boxes and classes, per look
    /head_camera/pose                       PoseInFrame (map)        where it believed the camera was
    /base_scan                              LaserScan (base_link)    every scan it took
    /odom                                   Odometry                 wheel odometry, ODOM_HZ
    /joint_states                           JointStates              the encoders, ODOM_HZ and at every frame
    /cmd_vel                                JointStates: "linear_x" and "angular_z" velocities
                                                                     each base command the mind sent
    /arm_controller/command                 JointStates (position: the target)   each joint target command
    /gripper_controller/gripper_action/goal JointStates "gripper": position the opening (NaN: relaxed),
                                                                     effort the max effort   each gripper goal
    /tf                                     FrameTransforms          believed: map->odom (at each
                                                                     laser correction), odom->base_link
                                                                     (odometry), base_link->camera
    /amcl_pose, /particlecloud              PoseInFrame, PosesInFrame after every laser correction
    /base_pose                              PoseInFrame              the belief it acted on, at each
                                                                     look and place (what
                                                                     localisation_error_m scores)
    /objects/estimated                      SceneUpdate              the object poses it estimated
                                                                     (all so far, in each update)
    /map                                    SceneUpdate              its map: tables and walls
    /obstacle_map                           PointCloud (map)         the obstacle voxels its arm plans
                                                                     around (1 cm centres), after each look
    /narration                              Log                      the executor's current step
    /truth/tf                               FrameTransforms          map->truth/base_link,
                                                                     truth/base_link->truth/head_camera...
    /truth/base_pose, /truth/head_camera/pose, /truth/objects       the same, as they were

The file's metadata holds the setup's outcome (the JSON `serve --sim --json` prints under
"outcome") and the run's labels.  A recorder that fails (a full disk) stops recording and
keeps the error; the run goes on untouched and ``close()`` raises it afterwards.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from breakfast_cli.base.errors import BreakfastError
from breakfast_cli.recording.files import partial_path, publish_file, require_record

ODOM_HZ = 20.0  # /odom, odom->base_link and the true base pose (the odometry arrives every physics step)
TRUTH_OBJECTS_HZ = 2.0  # /truth/objects between frames (objects move only when carried)
CAMERA_FRAME = "head_camera_rgb_optical_frame"
TRUTH_PREFIX = "truth/"
ESTIMATE_ALPHA = 0.55  # the estimated objects are drawn see-through over the true ones
MAP_RGBA = {"table": (0.62, 0.47, 0.32, 0.35), "wall": (0.85, 0.85, 0.82, 0.15)}

# topic -> the SDK's channel class name (foxglove.channels)
TOPICS = {
    "/head_camera/rgb/image_raw/compressed": "CompressedImageChannel",
    "/head_camera/depth_registered/image_raw": "RawImageChannel",
    "/head_camera/rgb/camera_info": "CameraCalibrationChannel",
    "/head_camera/rgb/detections": "ImageAnnotationsChannel",
    "/head_camera/pose": "PoseInFrameChannel",
    "/base_scan": "LaserScanChannel",
    "/odom": "OdometryChannel",
    "/joint_states": "JointStatesChannel",
    "/tf": "FrameTransformsChannel",
    "/amcl_pose": "PoseInFrameChannel",
    "/particlecloud": "PosesInFrameChannel",
    "/base_pose": "PoseInFrameChannel",
    "/objects/estimated": "SceneUpdateChannel",
    "/map": "SceneUpdateChannel",
    "/obstacle_map": "PointCloudChannel",
    "/narration": "LogChannel",
    "/truth/tf": "FrameTransformsChannel",
    "/truth/base_pose": "PoseInFrameChannel",
    "/truth/head_camera/pose": "PoseInFrameChannel",
    "/truth/objects": "SceneUpdateChannel",
}
# what the mind commanded: JointStates (a schema every MCAP reader decodes) on the Fetch controllers' topics
COMMAND_TOPICS = {"base": "/cmd_vel", "joints": "/arm_controller/command",
                  "gripper": "/gripper_controller/gripper_action/goal"}
TOPICS.update({topic: "JointStatesChannel" for topic in COMMAND_TOPICS.values()})


class McapRecorder:
    def __init__(self, path: Path, labels: dict | None = None):
        require_record()
        self.path = Path(path)
        self.tmp = None  # the partial file, made when the run starts (attach)
        self.labels = {k: v if isinstance(v, str) else json.dumps(v, sort_keys=True) for k, v in (labels or {}).items()}
        self.error: Exception | None = None
        self.counts: dict[str, int] = {}
        self._outcome: dict | None = None
        self._done = False
        self._attached = False
        self._writer = None
        self._ctx = None
        self._channels: dict = {}
        self._last: dict[str, int] = {}
        self._frame_t: dict[int, float] = {}
        self._estimates: dict = {}  # item -> its latest estimated entity
        self._odometry_seen = False
        self._next_odom = 0.0
        self._next_objects = 0.0

    # -- the observer's hooks (sessions/episode.py); none returns anything to the robot -----------------
    def attach(self, world, body) -> None:
        import foxglove

        self._world, self._body = world, body
        self._catalog, self._scene = world.catalog, world.scene
        self._attached = True
        try:
            self.path.absolute().parent.mkdir(parents=True, exist_ok=True)
            self.tmp = partial_path(self.path)
            self._ctx = foxglove.Context()
            self._writer = foxglove.open_mcap(self.tmp, allow_overwrite=True, context=self._ctx)
        except Exception as exc:  # noqa: BLE001 - the run goes on; close() reports it
            self.error = exc
            return
        self._guard(self._start, body.sim_time)

    def on_frame(self, t: float, frame) -> None:
        self._guard(self._frame, t, frame)

    def on_sensor(self, t: float, topic: str, data) -> None:
        self._guard(self._sensor, t, topic, data)

    def on_publish(self, t: float, topic: str, data) -> None:
        self._guard(self._published, t, topic, data)

    def on_command(self, t: float, kind: str, data) -> None:
        self._guard(self._command, t, kind, data)

    def finish(self) -> None:
        """The run is over (sessions/episode.py): nothing more is written until close() adds the outcome."""
        self._done = True
        if getattr(self, "_body", None) is not None:
            self._body.every(None, None, key="record")

    def close(self, outcome: dict | None = None) -> dict:
        """Store the scored outcome in the file's metadata, close the file and rename it into
        place; its facts for the outcome's "record" key (recording/setup.py calls it)."""
        self._outcome = None if outcome is None else dict(outcome)
        if not self._attached:
            raise BreakfastError(f"--record {self.path}: the recorder was never attached to a run")
        if self.error is None:
            self._done = False
            self._guard(self._write_metadata)
        try:
            self._close()
            if self.error is not None:
                raise BreakfastError(f"--record {self.path}: recording failed ({type(self.error).__name__}: {self.error})")
            size = publish_file(self.tmp, self.path)
        except OSError as exc:
            raise BreakfastError(f"--record {self.path}: cannot write it ({exc.strerror or exc})") from None
        finally:
            self._unlink_tmp()
        return {"path": str(self.path), "format": "mcap", "bytes": size, "messages": sum(self.counts.values()),
                "topics": len(self.counts)}

    def discard(self) -> None:
        """After a failed or interrupted run: no file under the final name, no partial left."""
        try:
            self._close()
        except Exception:  # noqa: BLE001 - discarding anyway
            pass
        self._unlink_tmp()

    # -- writing ---------------------------------------------------------------------------------
    def _guard(self, fn, *args) -> None:
        if self.error is not None or self._writer is None or self._done:
            return
        try:
            fn(*args)
        except Exception as exc:  # noqa: BLE001 - a recorder's fault must not reach the robot; raised by close()
            self.error = exc

    def _log(self, topic: str, t: float, message) -> None:
        from breakfast_cli.recording.messages import nanos

        ch = self._channels.get(topic)
        if ch is None:
            import foxglove.channels

            ch = getattr(foxglove.channels, TOPICS[topic])(topic, context=self._ctx)
            self._channels[topic] = ch
        # log times stay monotonic per topic (a detection is stamped with its frame's time)
        n = max(nanos(t), self._last.get(topic, 0))
        self._last[topic] = n
        ch.log(message, log_time=n)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _close(self) -> None:
        if self._attached and getattr(self, "_body", None) is not None:
            self._body.every(None, None, key="record")
        if self._writer is not None:
            writer, self._writer = self._writer, None
            for ch in self._channels.values():
                ch.close()
            writer.close()

    def _unlink_tmp(self) -> None:
        if self.tmp is None:
            return
        try:
            os.unlink(self.tmp)
        except OSError:  # not there (never opened, or renamed into place)
            pass

    def _write_metadata(self) -> None:
        self._writer.write_metadata("run", {**self.labels, "sim_seconds": f"{self._body.sim_time:.3f}",
                                            "writer": "breakfast-cli"})
        if self._outcome is not None:
            self._writer.write_metadata("outcome", {"json": json.dumps(self._outcome, sort_keys=True)})

    # -- what it writes -------------------------------------------------------------------------
    def _start(self, t: float) -> None:
        from breakfast_cli.house.geometry import table_boxes, wall_boxes
        from breakfast_cli.recording import messages as m

        tables = []
        for table in self._scene.tables.values():
            frame = m.planar((*table.center, table.yaw))
            tables += [(h, frame @ m.rigid(np.eye(3), c)) for h, c in table_boxes(table)]
        walls = [(h, m.rigid(np.eye(3), c)) for h, c in wall_boxes(self._scene)]
        self._log("/map", t, m.scene_update([m.boxes_entity(t, "tables", tables, MAP_RGBA["table"]),
                                             m.boxes_entity(t, "walls", walls, MAP_RGBA["wall"])]))
        self._truth_base(t)
        self._truth_objects(t)
        self._joints(t)
        self._body.every(1.0 / ODOM_HZ, lambda now: self._guard(self._joints, now), key="record")

    def _joints(self, t: float) -> None:
        """The encoders at ODOM_HZ (a Fetch publishes /joint_states at 100 Hz), as the Hardware reads them."""
        from breakfast_cli.port.fetch import SENSED
        from breakfast_cli.recording import messages as m

        self._log("/joint_states", t, m.joint_states(t, self._body.encoders(list(SENSED))))

    def _command(self, t: float, kind: str, data) -> None:
        from breakfast_cli.recording import messages as m

        self._log(COMMAND_TOPICS[kind], t, m.command(t, kind, data))

    def _truth_base(self, t: float) -> None:
        from breakfast_cli.recording import messages as m

        base = m.planar(self._body.true_base_pose())
        self._log("/truth/tf", t, m.transforms([m.transform(t, "map", TRUTH_PREFIX + "base_link", base)]))
        self._log("/truth/base_pose", t, m.pose_in_frame(t, "map", base))

    def _truth_objects(self, t: float) -> None:
        from breakfast_cli.recording import messages as m

        entities = []
        for name in self._world.bodies:
            obj = self._catalog.get(name)
            pos, quat = self._world.object_pose(name)
            mat = m.rigid(_rotation(quat), pos)
            entities.append(m.object_entity(t, name, obj.shape, obj.size, mat, (*obj.colour, 1.0), name))
        self._log("/truth/objects", t, m.scene_update(entities))
        self._next_objects = t + 1.0 / TRUTH_OBJECTS_HZ

    def _frame(self, t: float, frame) -> None:
        from breakfast_cli.recording import messages as m

        self._frame_t[int(frame.index)] = t
        self._log("/head_camera/rgb/image_raw/compressed", t, m.compressed_image(t, CAMERA_FRAME, frame.rgb))
        self._log("/head_camera/depth_registered/image_raw", t, m.depth_image(t, CAMERA_FRAME, frame.depth_mm()))
        cam = m.rigid(frame.pose.R, frame.pose.t)  # the TRUE camera (world side)
        base = m.planar(self._body.true_base_pose())
        self._log("/truth/tf", t, m.transforms([
            m.transform(t, "map", TRUTH_PREFIX + "base_link", base),
            m.transform(t, TRUTH_PREFIX + "base_link", TRUTH_PREFIX + CAMERA_FRAME, m.inverse(base) @ cam)]))
        self._log("/truth/base_pose", t, m.pose_in_frame(t, "map", base))
        self._log("/truth/head_camera/pose", t, m.pose_in_frame(t, "map", cam))
        self._truth_objects(t)

    def _sensor(self, t: float, topic: str, data) -> None:
        from breakfast_cli.recording import messages as m

        if topic == "scan":
            self._log("/base_scan", t, m.laser_scan(t, "base_link", data["ranges"], data["spec"]))
        elif topic == "odometry":
            self._odometry_seen = True
            if t + 1e-9 < self._next_odom:
                return
            self._next_odom = t + 1.0 / ODOM_HZ
            odom = data["pose"]
            self._log("/odom", t, m.odometry(t, odom))
            self._log("/tf", t, m.transforms([m.transform(t, "odom", "base_link", m.planar(odom))]))
            self._truth_base(t)
            if t + 1e-9 >= self._next_objects:
                self._truth_objects(t)
        elif topic == "joints":
            self._log("/joint_states", t, m.joint_states(t, data))

    def _published(self, t: float, topic: str, data) -> None:
        from breakfast_cli.recording import messages as m

        if topic == "narration":
            self._log("/narration", t, m.log(t, data["text"], "executor"))
        elif topic == "localisation":
            belief = m.planar(data["pose"])
            self._log("/amcl_pose", t, m.pose_in_frame(t, "map", belief))
            self._log("/particlecloud", t, m.poses_in_frame(t, "map", np.asarray(data["particles"], float)))
            # map->odom as the localiser published it (amcl's correction that puts the odometry's
            # base on the belief); from the belief and the odometry for a belief without it
            map_odom = (m.planar(data["map_to_odom"]) if "map_to_odom" in data
                        else belief @ m.inverse(m.planar(data["odom"])))
            self._log("/tf", t, m.transforms([m.transform(t, "map", "odom", map_odom)]))
        elif topic == "camera":
            base = m.planar(data["base"])
            cam = m.rigid(data["camera_pose"]["R"], data["camera_pose"]["t"])
            tfs = [m.transform(t, "base_link", CAMERA_FRAME, m.inverse(base) @ cam)]
            if not self._odometry_seen:  # a robot without odometry (the ideal one): its belief is the base
                tfs = [m.transform(t, "map", "odom", np.eye(4)), m.transform(t, "odom", "base_link", base)] + tfs
            self._log("/tf", t, m.transforms(tfs))
            self._log("/head_camera/rgb/camera_info", t, m.camera_calibration(t, CAMERA_FRAME, data["intrinsics"]))
            self._log("/head_camera/pose", t, m.pose_in_frame(t, "map", cam))
        elif topic == "detections":
            ft = self._frame_t.get(int(data["frame"]), t)
            self._log("/head_camera/rgb/detections", ft, m.image_annotations(ft, data["detections"]))
        elif topic == "object_estimate":
            obj = self._catalog.get(data["item"])
            yaw = data.get("yaw")
            mat = m.planar((data["position"][0], data["position"][1], 0.0 if yaw is None else yaw))
            mat[2, 3] = float(data["position"][2])
            self._estimates[data["item"]] = m.object_entity(t, data["item"], obj.shape, obj.size, mat,
                                                             (*obj.colour, ESTIMATE_ALPHA), f"{data['item']} (estimated)")
            # every estimate so far in each update: a viewer that seeks shows the latest message only
            self._log("/objects/estimated", t, m.scene_update(self._estimates.values()))
        elif topic == "obstacle_map":
            self._log("/obstacle_map", t, m.point_cloud(t, "map", data["points"]))
        elif topic == "belief_check":
            self._log("/base_pose", t, m.pose_in_frame(t, "map", m.planar(data["base"])))
            self._truth_base(t)


def _rotation(quat) -> np.ndarray:
    x, y, z, w = (float(v) for v in quat)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
