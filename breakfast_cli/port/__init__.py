"""The robot's port: the only way its mind reaches its sensors and motors.
May import house and base only (today: nothing of the project).

It imports nothing of the project: the world serves it (breakfast_cli.world.driver), the mind
holds it (breakfast_cli.robot), and only plain data crosses it.
"""
