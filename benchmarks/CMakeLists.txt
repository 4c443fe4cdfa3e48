# Google Benchmark micro-benchmarks (figures, never asserted by tests).
add_executable(bench_foundation bench_cloud.cpp)
target_link_libraries(bench_foundation PRIVATE afford_scene_source_core afford_common_pcl ${PCL_IO_LIBRARIES} benchmark::benchmark)
target_compile_definitions(bench_foundation PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")
target_include_directories(bench_foundation PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")

add_executable(bench_perception bench_perception.cpp pcl_baselines.cpp)
target_link_libraries(bench_perception PRIVATE afford_perception_core afford_scene_source_core benchmark::benchmark
  ${PCL_FEATURES_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_KDTREE_LIBRARIES})
target_compile_definitions(bench_perception PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")
target_include_directories(bench_perception PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")

add_executable(bench_affordances bench_affordances.cpp)
target_link_libraries(bench_affordances PRIVATE afford_affordance_hierarchy_dds afford_perception_core
  afford_scene_source_core benchmark::benchmark)
target_compile_definitions(bench_affordances PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")
target_include_directories(bench_affordances PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")

add_executable(bench_fusion bench_fusion.cpp)
target_link_libraries(bench_fusion PRIVATE afford_tools afford_hypothesis_fusion_core afford_perception_core afford_scene_source_core
                      benchmark::benchmark)

add_executable(bench_reachability bench_reachability.cpp)
target_link_libraries(bench_reachability PRIVATE afford_reachability_core benchmark::benchmark)
target_compile_definitions(bench_reachability PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")

add_executable(bench_demonstration bench_demonstration.cpp)
target_link_libraries(bench_demonstration PRIVATE afford_demonstration_learning_core benchmark::benchmark)

add_executable(bench_planning bench_planning.cpp)
target_link_libraries(bench_planning PRIVATE afford_planning_scenarios afford_reachability_core benchmark::benchmark)
target_compile_definitions(bench_planning PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")

add_executable(bench_ik bench_ik.cpp)
target_link_libraries(bench_ik PRIVATE afford_robot benchmark::benchmark)
target_compile_definitions(bench_ik PRIVATE AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}")

# The latency harness (launch_scripts/latency.sh): a program of its own, not Google Benchmark,
# since its cases span processes and hosts.
add_executable(bench_latency bench_latency.cpp)
target_link_libraries(bench_latency PRIVATE afford_dds)

# The FollowJointTrajectory round trip (goal -> accepted -> result) against the simulated controller.
add_executable(bench_action bench_action.cpp)
target_include_directories(bench_action PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
target_link_libraries(bench_action PRIVATE afford_sim_controller_dds benchmark::benchmark)
