# Reachability: whole-body stability maps from the robot model and reachable
# hypotheses with their hotspots (whole-body paper III-B to III-D, eqs. 8-14).
afford_add_component(reachability
  CORE src/support.cpp src/stability_map.cpp src/map_builder.cpp src/map_render.cpp src/map_tools.cpp src/reachable.cpp
       src/stance.cpp
  CORE_PUBLIC afford_common afford_robot
  CORE_PRIVATE opencv_imgproc opencv_imgcodecs opencv_core Threads::Threads
  DDS src/reachability_messages.cpp src/reachability_node.cpp
  MAIN src/reachability_main.cpp)
