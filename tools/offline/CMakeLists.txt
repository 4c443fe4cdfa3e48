# afford_tools: what the offline tools (afford_eval, the benchmarks, the visualizer's --png mode)
# compose from several components' cores, so that no component reaches into another.
add_library(afford_tools STATIC src/extraction_samples.cpp src/offline_affordances.cpp)
target_include_directories(afford_tools PUBLIC include)
target_link_libraries(afford_tools PUBLIC afford_affordance_hierarchy_core afford_hypothesis_fusion_core
  afford_visualizer_core afford_common_pcl PRIVATE afford_perception_core afford_scene_source_core)
