"""A Foxglove layout for the recordings, built with the SDK's layout types (foxglove.layouts).

    text = layout_json()    # what `breakfast record layout OUT.json` writes; import it in
                            # Foxglove (Layouts > Import from file) and open a recording

Left: the head camera's colour image with the detections drawn on it, and its depth.
Middle: the 3D scene in the map frame: the robot's map, the laser scan on its believed base,
its particle cloud, its obstacle map of the tables (red cubes), the belief it acted on (blue) beside the true base (green), the object
poses it estimated (see-through) beside the true ones.  Right: the executor's narration, and
the believed against the true base position over time.
"""

from __future__ import annotations

BELIEF, TRUTH, OBSTACLE = "#3b82f6", "#22c55e", "#ef4444"


def layout():
    import foxglove.layouts as fl

    image = fl.ImagePanel(title="head camera: what it saw and detected", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic="/head_camera/rgb/image_raw/compressed",
                                      calibration_topic="/head_camera/rgb/camera_info",
                                      annotations={"/head_camera/rgb/detections": fl.ImageAnnotationSettings(visible=True)},
                                      synchronize=True)))
    depth = fl.ImagePanel(title="head camera: depth (mm)", config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic="/head_camera/depth_registered/image_raw",
                                      calibration_topic="/head_camera/rgb/camera_info", color_map="turbo",
                                      min_value=350.0, max_value=4000.0)))
    pose = lambda colour: fl.BaseRendererPoseTopicSettings(visible=True, type="arrow", color=colour)  # noqa: E731
    scene = fl.ThreeDeePanel(title="the map frame: belief (blue arrows, see-through objects) beside truth (green arrows, solid objects)",
                             config=fl.ThreeDeeConfig(fixed_frame="map", follow_tf="map", topics={
                                 "/map": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                                 "/base_scan": fl.BaseRendererLaserScanTopicSettings(visible=True),
                                 "/particlecloud": fl.BaseRendererPosesTopicSettings(visible=True, type="arrow"),
                                 "/base_pose": pose(BELIEF),
                                 "/amcl_pose": pose(BELIEF),
                                 "/truth/base_pose": pose(TRUTH),
                                 "/objects/estimated": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                                 "/obstacle_map": fl.BaseRendererPointCloudTopicSettings(  # 1 cm voxels, the latest map
                                     visible=True, point_shape="cube", cube_size=0.01, decay_time=0.0,
                                     color_mode="flat", flat_color=OBSTACLE),
                                 "/truth/objects": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
                             }))
    narration = fl.LogPanel(title="the executor's steps", config=fl.LogConfig(topic_to_render="/narration"))
    series = lambda path, label, colour: fl.PlotSeries(value=path, label=label, color=colour)  # noqa: E731
    plot = fl.PlotPanel(title="base position: believed at its looks and places, and true", config=fl.PlotConfig(
        paths=[series("/base_pose.pose.position.x", "believed x", BELIEF),
               series("/truth/base_pose.pose.position.x", "true x", TRUTH),
               series("/base_pose.pose.position.y", "believed y", "#a855f7"),
               series("/truth/base_pose.pose.position.y", "true y", "#eab308")]))
    column = lambda *panels: fl.SplitContainer(direction="column", items=[fl.SplitItem(content=p) for p in panels])  # noqa: E731
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=1, content=column(image, depth)),
        fl.SplitItem(proportion=2, content=scene),
        fl.SplitItem(proportion=1, content=column(narration, plot)),
    ]))


def layout_json() -> str:
    from breakfast_cli.recording.files import require_record

    require_record()
    return layout().to_json()
