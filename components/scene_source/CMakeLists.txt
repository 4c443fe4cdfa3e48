# Scene source: a camera's frames (built-in synthetic scenes, cloud files, sequences) on
# /afford/camera/points with its pose and IMU.
afford_add_component(scene_source
  CORE src/readers.cpp src/writers.cpp src/cloud_files.cpp src/scenes.cpp src/synthetic.cpp src/source.cpp
       src/camera_pose.cpp
  CORE_PUBLIC afford_common nlohmann_json::nlohmann_json
  CORE_PRIVATE afford_common_pcl ${PCL_IO_LIBRARIES} opencv_imgcodecs opencv_core
  DDS src/scene_source_node.cpp src/options.cpp
  MAIN src/scene_source_main.cpp)
