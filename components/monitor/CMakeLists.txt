# Monitor: every component's status and the topics' rates, contents and sizes, live. A listener:
# the node publishes nothing.
afford_add_component(monitor
  CORE src/topic_stats.cpp src/snapshot.cpp
  CORE_PUBLIC afford_common
  CORE_PRIVATE afford_common_pcl opencv_imgproc opencv_imgcodecs opencv_core
  DDS src/monitor_node.cpp
  DDS_PUBLIC nlohmann_json::nlohmann_json
  DDS_PRIVATE afford_common_pcl
  MAIN src/monitor_main.cpp)
