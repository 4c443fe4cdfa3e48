# Perception (issue 3), in progress: the depth model, temporal fusion and cell-based plane segmentation so far.
add_library(afford_perception_core STATIC
  src/depth_model.cpp
  src/temporal_fusion.cpp
  src/plane_segmentation.cpp
  src/evaluation.cpp
  src/curved_primitives.cpp)
target_include_directories(afford_perception_core PUBLIC include)
target_link_libraries(afford_perception_core PUBLIC afford_common afford_common_pcl
  PRIVATE ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES})
