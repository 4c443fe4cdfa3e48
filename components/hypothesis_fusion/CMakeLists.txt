# Hypothesis fusion: action observations fused over time, a UKF on manifolds per pose
# and a 2-state HMM per affordance (fusion paper III-C).
add_library(afford_hypothesis_fusion_core STATIC src/fusion.cpp src/patch_heuristics.cpp src/snapshot.cpp src/ukf.cpp)
target_include_directories(afford_hypothesis_fusion_core PUBLIC include)
target_link_libraries(afford_hypothesis_fusion_core PUBLIC afford_common PRIVATE nanoflann::nanoflann)

add_library(afford_hypothesis_fusion_dds STATIC src/fusion_messages.cpp src/fusion_node.cpp)
target_link_libraries(afford_hypothesis_fusion_dds PUBLIC afford_hypothesis_fusion_core afford_dds)

add_executable(afford_hypothesis_fusion src/fusion_main.cpp)
target_link_libraries(afford_hypothesis_fusion PRIVATE afford_hypothesis_fusion_dds)
