# Perception (issue 3), in progress: the depth model and temporal fusion so far.
add_library(afford_perception_core STATIC
  src/depth_model.cpp
  src/temporal_fusion.cpp)
target_include_directories(afford_perception_core PUBLIC include)
target_link_libraries(afford_perception_core PUBLIC afford_common)
