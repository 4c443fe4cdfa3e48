# afford_pipeline (issue 7): every node in one process, one task, a summary and pictures. A tool
# that composes components (DESIGN.md style rule 9).
add_executable(afford_pipeline src/pipeline_main.cpp)
target_link_libraries(afford_pipeline PRIVATE afford_scene_source_dds afford_perception_dds afford_affordance_hierarchy_dds
  afford_hypothesis_fusion_dds afford_demonstration_learning_dds afford_reachability_dds afford_reach_planner_dds
  afford_execution_planning_dds afford_visualizer_core afford_common_pcl)
