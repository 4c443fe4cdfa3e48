# Visualizer: affordances drawn like the hierarchy paper's Figs. 10-12, to PNG (the core, which
# afford_draw and the pipeline's pictures use) and as a MarkerArray on /afford/markers (the node).
afford_add_component(visualizer
  CORE src/render.cpp src/canvas.cpp src/pictures.cpp
  CORE_PUBLIC afford_common afford_robot
  CORE_PRIVATE afford_common_pcl opencv_imgproc opencv_imgcodecs opencv_core
  DDS src/markers.cpp src/visualizer_node.cpp
  MAIN src/visualizer_main.cpp)
