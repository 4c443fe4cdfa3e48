# afford_eval: a tool that composes components (DESIGN.md style rule 9 allows it to link several).
# The perception evaluation as a library of its own, for its tests.
add_library(afford_eval_perception STATIC src/perception_eval.cpp)
target_include_directories(afford_eval_perception PUBLIC src)
target_link_libraries(afford_eval_perception PUBLIC afford_perception_core afford_scene_source_core nlohmann_json::nlohmann_json
  PRIVATE opencv_imgcodecs)

# ... and the affordance evaluation.
add_library(afford_eval_affordances STATIC src/affordance_eval.cpp)
target_include_directories(afford_eval_affordances PUBLIC src)
target_link_libraries(afford_eval_affordances PUBLIC afford_eval_perception afford_affordance_hierarchy_core
  afford_perception_core afford_visualizer_core afford_scene_source_core nlohmann_json::nlohmann_json)

add_executable(afford_eval src/eval_main.cpp src/fusion_eval.cpp src/demonstration_eval.cpp src/planning_eval.cpp)
target_link_libraries(afford_eval PRIVATE afford_tools afford_eval_affordances afford_eval_perception afford_planning_scenarios afford_demonstration_learning_core afford_hypothesis_fusion_core afford_perception_core afford_affordance_hierarchy_core afford_visualizer_core afford_scene_source_core afford_common_pcl opencv_imgcodecs
  nlohmann_json::nlohmann_json)
target_compile_definitions(afford_eval PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")
