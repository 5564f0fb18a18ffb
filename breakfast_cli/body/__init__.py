"""The robot's design as data, read by world and mind alike: datasheet, sensor specs, head-camera geometry.
May import house and base only; no pybullet, no truth.
"""
