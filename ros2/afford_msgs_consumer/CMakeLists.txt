# A ROS 2-side consumer of afford_msgs, built by tests/interop/rosidl_packages.sh: it compiles only
# if the generated C++ types have the fields and constants afford's nodes use.
cmake_minimum_required(VERSION 3.16)
project(afford_msgs_consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(afford_msgs REQUIRED)
add_executable(afford_msgs_consumer consumer.cpp)
if(TARGET afford_msgs::afford_msgs__rosidl_generator_cpp)
  target_link_libraries(afford_msgs_consumer afford_msgs::afford_msgs__rosidl_generator_cpp)
else()
  target_include_directories(afford_msgs_consumer PRIVATE ${afford_msgs_INCLUDE_DIRS})
endif()
