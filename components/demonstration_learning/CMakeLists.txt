# Demonstration learning: shared grasp affordances from demonstration, a topic model
# trained by collapsed Gibbs sampling, canonical orientations by Dimroth-Watson EM
# (demonstration paper III-V).
afford_add_component(demonstration_learning
  CORE src/dimroth_watson.cpp src/demonstrations.cpp src/model.cpp src/model_tools.cpp src/synthetic.cpp
       src/segments.cpp
  CORE_PUBLIC afford_common
  CORE_PRIVATE nlohmann_json::nlohmann_json
  DDS src/demonstration_node.cpp
  MAIN src/demonstration_main.cpp)
