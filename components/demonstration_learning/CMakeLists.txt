# Demonstration learning (issue 8): shared grasp affordances from demonstration, a topic model
# trained by collapsed Gibbs sampling, canonical orientations by Dimroth-Watson EM
# (demonstration paper III-V).
add_library(afford_demonstration_learning_core STATIC
  src/dimroth_watson.cpp src/demonstrations.cpp src/model.cpp src/synthetic.cpp)
target_include_directories(afford_demonstration_learning_core PUBLIC include)
target_link_libraries(afford_demonstration_learning_core PUBLIC afford_common PRIVATE nlohmann_json::nlohmann_json)
