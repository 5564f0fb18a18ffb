# control_msgs/GripperCommand: the gap to open to (m) and the most effort to use (N).
float64 position
float64 max_effort
