# Reach planner: OMPL in joint space, FCL against the scene's primitives, the occupancy
# octree and the robot itself; KDL inverse kinematics for the goals.
afford_add_component(reach_planner
  CORE src/collision_environment.cpp src/trajectory.cpp src/reach_planner.cpp
  CORE_PUBLIC afford_common afford_robot
  CORE_PRIVATE ${OMPL_LIBRARIES} fcl ${OCTOMAP_LIBRARIES}
  DDS src/planner_messages.cpp src/reach_planner_node.cpp
  MAIN src/reach_planner_main.cpp)
target_include_directories(afford_reach_planner_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
