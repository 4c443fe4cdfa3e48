# One directory per component: afford_<name>_core (algorithm, no DDS), afford_<name>_dds (the
# node) and the afford_<name> executable.
add_subdirectory(scene_source)
add_subdirectory(monitor)
add_subdirectory(perception)
add_subdirectory(affordance_hierarchy)
add_subdirectory(hypothesis_fusion)
add_subdirectory(reachability)
add_subdirectory(demonstration_learning)
add_subdirectory(reach_planner)
add_subdirectory(robot_state)
add_subdirectory(sim_controller)
add_subdirectory(execution_planning)
add_subdirectory(visualizer)
