"""The robot's mind: its self-model, pose estimate, navigation, grasping and the executor.
May import perception, planning, body, house, base (and memory, recording, creativity); never world or sessions.

It sees the world only through a Hardware (camera frames, laser scans, joint encoders, touch,
odometry) and acts only through its motor commands; the import-linter contract "mind"
(pyproject.toml) and tests/test_robot_mind.py check that no module here reads the world's truth."""
