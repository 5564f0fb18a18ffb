"""Perception from RGB-D only: table plane, object segments, a trained classifier, 3D lifting.
May import memory, body, port, house, base; never world, robot, synthetic or above.

    from breakfast_cli.perception.detector import load_detector
    det = load_detector()                      # the shipped model (data/perception/)
    dets = det.detect(frame.rgb, frame.depth, frame.intrinsics, frame.pose)
    # -> list[Detection(label, score, box=(x, y, w, h), position=(x, y, z) world m)]

No ground truth enters this package's inference path: it sees pixels, depth and the camera
pose (the robot's own kinematics), nothing else.  Training labels come from the renderer's
label mask (synthetic/dataset.py) and are used only to fit and score the model.
"""
