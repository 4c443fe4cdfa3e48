# Robot state: /tf and /tf_static of the robot's links from /joint_states and the URDF (what
# robot_state_publisher does in a ROS 2 system). No algorithm of its own beyond the robot model's
# forward kinematics, so no _core library.
add_library(afford_robot_state_dds STATIC src/robot_state_node.cpp)
target_include_directories(afford_robot_state_dds PUBLIC include)
target_link_libraries(afford_robot_state_dds PUBLIC afford_robot afford_dds)

add_executable(afford_robot_state src/robot_state_main.cpp)
target_link_libraries(afford_robot_state PRIVATE afford_robot_state_dds)
