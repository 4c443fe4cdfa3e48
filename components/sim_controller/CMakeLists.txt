# Simulated controller: a FollowJointTrajectory action server that follows trajectories in time
# with a perfect plant and publishes /joint_states, for running the loop without a robot.
afford_add_component(sim_controller
  CORE src/trajectory_follower.cpp
  CORE_PUBLIC afford_robot
  DDS src/sim_controller_node.cpp
  MAIN src/sim_controller_main.cpp)
