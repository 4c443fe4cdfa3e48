# Hypothesis fusion: action observations fused over time, a UKF on manifolds per pose
# and a 2-state HMM per affordance (fusion paper III-C).
afford_add_component(hypothesis_fusion
  CORE src/fusion.cpp src/patch_heuristics.cpp src/snapshot.cpp src/ukf.cpp
  CORE_PUBLIC afford_common
  CORE_PRIVATE nanoflann::nanoflann
  DDS src/fusion_messages.cpp src/fusion_node.cpp
  MAIN src/fusion_main.cpp)
