# Reach planner: OMPL in joint space, FCL against the scene's primitives, the occupancy
# octree and the robot itself; KDL inverse kinematics for the goals.
add_library(afford_reach_planner_core STATIC src/collision_environment.cpp src/trajectory.cpp src/reach_planner.cpp)
target_include_directories(afford_reach_planner_core PUBLIC include)
target_include_directories(afford_reach_planner_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(afford_reach_planner_core PUBLIC afford_common afford_robot
  PRIVATE ${OMPL_LIBRARIES} fcl ${OCTOMAP_LIBRARIES})

add_library(afford_reach_planner_dds STATIC src/planner_messages.cpp src/reach_planner_node.cpp)
target_link_libraries(afford_reach_planner_dds PUBLIC afford_reach_planner_core afford_dds)

add_executable(afford_reach_planner src/reach_planner_main.cpp)
target_link_libraries(afford_reach_planner PRIVATE afford_reach_planner_dds)
