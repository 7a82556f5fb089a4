# control_msgs/FollowJointTrajectory (and the JointTolerance it carries) from the published
# definitions (control_msgs 1.5.2, the Noetic release); see package.xml.
cmake_minimum_required(VERSION 3.0.2)
project(control_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation actionlib_msgs std_msgs trajectory_msgs)
add_message_files(FILES JointTolerance.msg)
add_action_files(FILES FollowJointTrajectory.action)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs trajectory_msgs)
catkin_package(CATKIN_DEPENDS message_runtime actionlib_msgs std_msgs trajectory_msgs)
