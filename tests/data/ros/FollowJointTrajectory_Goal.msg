# The goal of control_msgs/action/FollowJointTrajectory, from github.com/ros-controls/control_msgs
# (control_msgs/action/FollowJointTrajectory.action, Apache-2.0): the fields every ROS 2 release
# has; newer releases add component_path_tolerance, component_goal_tolerance and priority,
# which a goal leaves at their defaults.
trajectory_msgs/JointTrajectory trajectory
trajectory_msgs/MultiDOFJointTrajectory multi_dof_trajectory
control_msgs/JointTolerance[] path_tolerance
control_msgs/JointTolerance[] goal_tolerance
builtin_interfaces/Duration goal_time_tolerance
