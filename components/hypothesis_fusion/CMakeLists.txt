# Hypothesis fusion (issue 6): action observations fused over time, a UKF on manifolds per pose
# and a 2-state HMM per affordance (fusion paper III-C).
add_library(afford_hypothesis_fusion_core STATIC src/fusion.cpp)
target_include_directories(afford_hypothesis_fusion_core PUBLIC include)
target_link_libraries(afford_hypothesis_fusion_core PUBLIC afford_common PRIVATE nanoflann::nanoflann)
