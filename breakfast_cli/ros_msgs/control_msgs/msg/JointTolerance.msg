# control_msgs/JointTolerance: 0 leaves a tolerance at the server's default, -1 erases it.
string name
float64 position
float64 velocity
float64 acceleration
