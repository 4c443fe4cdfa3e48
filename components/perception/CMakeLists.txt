# Perception: primitives, surface patches and occupancy from organized RGB-D clouds.
add_library(afford_perception_core STATIC
  src/depth_model.cpp
  src/temporal_fusion.cpp
  src/plane_segmentation.cpp
  src/curved_primitives.cpp
  src/surface_geometry.cpp
  src/primitives.cpp
  src/rings.cpp
  src/surface_patches.cpp
  src/occupancy.cpp
  src/pipeline.cpp
  src/evaluation.cpp)
target_include_directories(afford_perception_core PUBLIC include)
target_include_directories(afford_perception_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(afford_perception_core PUBLIC afford_common afford_common_pcl
  PRIVATE ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${OCTOMAP_LIBRARIES}
  opencv_imgproc opencv_core)

add_library(afford_perception_dds STATIC src/perception_messages.cpp src/perception_node.cpp)
target_link_libraries(afford_perception_dds PUBLIC afford_perception_core afford_dds)

add_executable(afford_perception src/perception_main.cpp)
target_link_libraries(afford_perception PRIVATE afford_perception_dds)
