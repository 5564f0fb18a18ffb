"""The robot's port: the only way its mind reaches its sensors and motors.

It imports nothing of the project: the world serves it (breakfast_cli.world.driver), the mind
holds it (breakfast_cli.robot), and only plain data crosses it.  Its other implementation,
ros_port.RosFetchPort, is the same door over ROS 1 onto a Fetch; it builds its camera frames
as the world's camera does (breakfast_cli.world.camera.Frame, a plain dataclass).
"""
