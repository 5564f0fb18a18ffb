"""The robot's port: the only way its mind reaches its sensors and motors.
May import body (the camera's Frame), ros_msgs (a Fetch's ROS interfaces), house and base only.

Plain data crosses it: the world serves it (breakfast_cli.world.driver), the mind
holds it (breakfast_cli.robot), and only plain data crosses it.  Its other implementation,
ros_port.RosFetchPort, is the same door over ROS 1 onto a Fetch; it builds its camera frames
as the world's camera does (breakfast_cli.body.camera.Frame, a plain dataclass).
"""
