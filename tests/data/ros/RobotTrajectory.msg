# moveit_msgs/msg/RobotTrajectory, from github.com/moveit/moveit_msgs (msg/RobotTrajectory.msg,
# BSD-3-Clause); releases since 2023 add string group_name, which a trajectory leaves empty.
trajectory_msgs/JointTrajectory joint_trajectory
trajectory_msgs/MultiDOFJointTrajectory multi_dof_joint_trajectory
