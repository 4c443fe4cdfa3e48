add_library(afford_scene_source_core STATIC
  src/readers.cpp
  src/writers.cpp
  src/cloud_files.cpp
  src/scenes.cpp
  src/synthetic.cpp
  src/source.cpp
  src/camera_pose.cpp)
target_include_directories(afford_scene_source_core PUBLIC include)
target_link_libraries(afford_scene_source_core
  PUBLIC afford_common nlohmann_json::nlohmann_json
  PRIVATE afford_common_pcl ${PCL_IO_LIBRARIES} opencv_imgcodecs opencv_core)

add_library(afford_scene_source_dds STATIC src/scene_source_node.cpp src/options.cpp)
target_link_libraries(afford_scene_source_dds PUBLIC afford_scene_source_core afford_dds)

add_executable(afford_scene_source src/scene_source_main.cpp)
target_link_libraries(afford_scene_source PRIVATE afford_scene_source_dds)
