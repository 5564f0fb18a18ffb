"""The simulated world: bodies, physics, rendering, sensors, ground truth and the scorer that reads it.
May import recording, port, body, house, base (and planning, perception, creativity, memory); never robot or sessions.

The robot's mind (breakfast_cli.robot) gets only a Hardware from here.  Importing this package is cheap; pybullet is imported where it is used."""
