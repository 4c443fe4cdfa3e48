# afford_msgs as a ROS 2 interface package: copy this directory into a colcon workspace's src/,
# put the IDL files of afford's idl/afford_msgs/msg/ into its msg/ unchanged, and build it with
# colcon. Every ROS 2 node can then publish and subscribe to the afford topics with the types
# named exactly as afford registers them (afford_msgs::msg::dds_::T_).
cmake_minimum_required(VERSION 3.16)
project(afford_msgs C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators QUIET)  # a ROS 2 distribution; else rosidl's generators alone
if(NOT rosidl_default_generators_FOUND)
  find_package(rosidl_cmake REQUIRED)
  find_package(rosidl_generator_c REQUIRED)
  find_package(rosidl_generator_cpp REQUIRED)
  find_package(rosidl_typesupport_introspection_c REQUIRED)
  find_package(rosidl_typesupport_introspection_cpp REQUIRED)
endif()
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(trajectory_msgs REQUIRED)

file(GLOB interfaces RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/msg/*.idl")
list(SORT interfaces)
if(NOT interfaces)
  message(FATAL_ERROR "${CMAKE_CURRENT_SOURCE_DIR}/msg has no .idl files: copy afford's idl/afford_msgs/msg/*.idl there")
endif()
rosidl_generate_interfaces(${PROJECT_NAME} ${interfaces}
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs trajectory_msgs)
if(rosidl_default_generators_FOUND)
  ament_export_dependencies(rosidl_default_runtime)
endif()
ament_package()
