# control_msgs/msg/JointTolerance, from github.com/ros-controls/control_msgs
# (control_msgs/msg/JointTolerance.msg, Apache-2.0), comments left out.
string name
float64 position
float64 velocity
float64 acceleration
float64 effort
