# Simulated controller: a FollowJointTrajectory action server that follows trajectories in time
# with a perfect plant and publishes /joint_states, for running the loop without a robot.
add_library(afford_sim_controller_core STATIC src/trajectory_follower.cpp)
target_include_directories(afford_sim_controller_core PUBLIC include)
target_link_libraries(afford_sim_controller_core PUBLIC afford_robot)

add_library(afford_sim_controller_dds STATIC src/sim_controller_node.cpp)
target_link_libraries(afford_sim_controller_dds PUBLIC afford_sim_controller_core afford_dds)

add_executable(afford_sim_controller src/sim_controller_main.cpp)
target_link_libraries(afford_sim_controller PRIVATE afford_sim_controller_dds)
