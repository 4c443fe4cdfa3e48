# Monitor: every component's status and the topics' rates, latencies and sizes, live.
afford_add_component(monitor
  CORE src/topic_stats.cpp
  MAIN src/monitor_main.cpp
  MAIN_LIBS afford_dds afford_common_pcl nlohmann_json::nlohmann_json opencv_imgproc opencv_imgcodecs opencv_core)
