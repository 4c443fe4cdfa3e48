# Perception: primitives, surface patches and occupancy from organized RGB-D clouds.
afford_add_component(perception
  CORE src/depth_model.cpp src/temporal_fusion.cpp src/plane_segmentation.cpp src/curved_primitives.cpp
       src/surface_geometry.cpp src/primitives.cpp src/rings.cpp src/surface_patches.cpp src/occupancy.cpp
       src/pipeline.cpp src/evaluation.cpp
  CORE_PUBLIC afford_common afford_common_pcl
  CORE_PRIVATE ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${OCTOMAP_LIBRARIES} opencv_imgproc
               opencv_core
  DDS src/perception_messages.cpp src/perception_node.cpp
  MAIN src/perception_main.cpp)
target_include_directories(afford_perception_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
