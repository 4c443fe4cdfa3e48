# Robot state: /tf and /tf_static of the robot's links from /joint_states and the URDF (what
# robot_state_publisher does in a ROS 2 system). No algorithm of its own beyond the robot model's
# forward kinematics, so no _core library.
afford_add_component(robot_state
  DDS src/robot_state_node.cpp
  DDS_PUBLIC afford_robot
  MAIN src/robot_state_main.cpp)
