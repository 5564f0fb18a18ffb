"""The PyBullet household (world.py), object models (objects.py) and the head camera (camera.py).

Importing this package is cheap; pybullet is imported by the modules that need it.
"""
