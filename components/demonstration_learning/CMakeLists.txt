# Demonstration learning: shared grasp affordances from demonstration, a topic model
# trained by collapsed Gibbs sampling, canonical orientations by Dimroth-Watson EM
# (demonstration paper III-V).
add_library(afford_demonstration_learning_core STATIC
  src/dimroth_watson.cpp src/demonstrations.cpp src/model.cpp src/synthetic.cpp src/segments.cpp)
target_include_directories(afford_demonstration_learning_core PUBLIC include)
target_link_libraries(afford_demonstration_learning_core PUBLIC afford_common PRIVATE nlohmann_json::nlohmann_json)

add_library(afford_demonstration_learning_dds STATIC src/demonstration_node.cpp)
target_link_libraries(afford_demonstration_learning_dds PUBLIC afford_demonstration_learning_core afford_dds)

add_executable(afford_demonstration_learning src/demonstration_main.cpp)
target_link_libraries(afford_demonstration_learning PRIVATE afford_demonstration_learning_dds)
