# afford_common: pure C++ (geometry, config, logging, PointCloud2 layout, command lines, the
# domain side of the wire's concepts in afford/domain); no DDS.
add_library(afford_common STATIC
  src/error.cpp
  src/geometry.cpp
  src/config.cpp
  src/log.cpp
  src/cloud_message.cpp
  src/command_line.cpp
  src/tf_buffer.cpp
  src/memory.cpp
  src/hash.cpp
  src/binary_file.cpp
  src/domain/primitive.cpp)
target_include_directories(afford_common PUBLIC include)
target_link_libraries(afford_common PUBLIC Eigen3::Eigen spdlog::spdlog fmt::fmt PRIVATE yaml-cpp CLI11::CLI11)

# afford_common_pcl: PointCloud2 layout <-> PCL. Only code that handles points links it.
add_library(afford_common_pcl STATIC src/point_cloud.cpp src/cloud_intrinsics.cpp)
target_link_libraries(afford_common_pcl PUBLIC afford_common ${PCL_COMMON_LIBRARIES})
target_include_directories(afford_common_pcl SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(afford_common_pcl PUBLIC ${PCL_DEFINITIONS})

# afford_dds: the node runtime (participant, typed readers/writers, heartbeat, shutdown) and
# IDL <-> domain conversions. Only *_dds targets and tools link it.
add_library(afford_dds STATIC
  src/dds/participant.cpp
  src/dds/node.cpp
  src/dds/shutdown.cpp
  src/dds/conversions.cpp
  src/dds/affordance_array.cpp
  src/dds/domain_messages.cpp
  src/dds/cli.cpp
  src/dds/input.cpp
  src/dds/realtime.cpp
  src/dds/tf_listener.cpp
  src/dds/service.cpp
  src/dds/action.cpp
  src/dds/removal_guard.cpp)
target_link_libraries(afford_dds PUBLIC afford_common afford_idl fastrtps Threads::Threads)
target_compile_definitions(afford_dds PRIVATE AFFORD_DEFAULT_QOS_FILE="${AFFORD_QOS_FILE}")

# afford_robot: the robot model (URDF with urdfdom -> KDL kinematics and masses, FCL collision
# shapes), shared by reachability, execution planning and the reach planner.
add_library(afford_robot STATIC src/robot/robot_model.cpp src/robot/kinematic_chain.cpp src/robot/joint_state.cpp)
target_include_directories(afford_robot PUBLIC include)
target_compile_definitions(afford_robot PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")
target_link_libraries(afford_robot
  PUBLIC afford_common Eigen3::Eigen
  PRIVATE ${urdfdom_LIBRARIES} ${orocos_kdl_LIBRARIES} fcl console_bridge::console_bridge)
target_include_directories(afford_robot SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS} ${orocos_kdl_INCLUDE_DIRS})
