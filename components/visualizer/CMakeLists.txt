# Visualizer: affordances drawn like the hierarchy paper's Figs. 10-12, to PNG (the core, which
# afford_draw and the pipeline's pictures use) and as a MarkerArray (the node).
add_library(afford_visualizer_core STATIC src/render.cpp src/canvas.cpp src/pictures.cpp)
target_include_directories(afford_visualizer_core PUBLIC include)
target_link_libraries(afford_visualizer_core PUBLIC afford_common afford_robot
  PRIVATE afford_common_pcl opencv_imgproc opencv_imgcodecs opencv_core)

# The node: /afford/affordances as rviz2 markers on /afford/markers.
add_library(afford_visualizer_dds STATIC src/markers.cpp src/visualizer_node.cpp)
target_link_libraries(afford_visualizer_dds PUBLIC afford_visualizer_core afford_dds)

add_executable(afford_visualizer src/visualizer_main.cpp)
target_link_libraries(afford_visualizer PRIVATE afford_visualizer_dds)
