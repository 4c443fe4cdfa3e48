# Reachability: whole-body stability maps from the robot model and reachable
# hypotheses with their hotspots (whole-body paper III-B to III-D, eqs. 8-14).
add_library(afford_reachability_core STATIC
  src/support.cpp src/stability_map.cpp src/map_builder.cpp src/map_render.cpp src/reachable.cpp src/stance.cpp)
target_include_directories(afford_reachability_core PUBLIC include)
target_link_libraries(afford_reachability_core PUBLIC afford_common afford_robot PRIVATE opencv_imgproc opencv_imgcodecs opencv_core Threads::Threads)

add_library(afford_reachability_dds STATIC src/reachability_messages.cpp src/reachability_node.cpp)
target_link_libraries(afford_reachability_dds PUBLIC afford_reachability_core afford_dds)

add_executable(afford_reachability src/reachability_main.cpp)
target_link_libraries(afford_reachability PRIVATE afford_reachability_dds)
