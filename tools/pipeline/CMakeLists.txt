# The planning scenarios: perception, hierarchy, reachability, selection and the
# reach planner in-process on one frame of a built-in scene; afford_eval, the end-to-end test and
# bench_planning use them.
add_library(afford_planning_scenarios STATIC src/scenarios.cpp)
target_include_directories(afford_planning_scenarios PUBLIC include)
target_link_libraries(afford_planning_scenarios PUBLIC afford_execution_planning_core afford_reach_planner_dds
  afford_reachability_core PRIVATE afford_perception_dds afford_affordance_hierarchy_core afford_scene_source_core
  afford_common_pcl)

# afford_pipeline: every node in one process, one task, a summary and pictures. A tool
# that composes components (DESIGN.md style rule 9).
add_executable(afford_pipeline src/pipeline_main.cpp)
target_link_libraries(afford_pipeline PRIVATE afford_scene_source_dds afford_perception_dds afford_affordance_hierarchy_dds
  afford_hypothesis_fusion_dds afford_demonstration_learning_dds afford_reachability_dds afford_reach_planner_dds
  afford_execution_planning_dds afford_sim_controller_dds afford_planning_scenarios afford_visualizer_dds afford_common_pcl)
