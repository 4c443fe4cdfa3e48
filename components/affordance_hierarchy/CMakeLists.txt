# Affordance hierarchy: embodiments, decision functions, primitive and pair
# properties. No PCL: it sees primitives as afford/domain/primitive.hpp gives them.
add_library(afford_affordance_hierarchy_core STATIC src/embodiment.cpp src/properties.cpp src/hierarchy.cpp
  src/extraction.cpp src/compiled.cpp src/rules.cpp src/actions.cpp)
target_include_directories(afford_affordance_hierarchy_core PUBLIC include)
target_link_libraries(afford_affordance_hierarchy_core PUBLIC afford_common PRIVATE yaml-cpp)
target_compile_definitions(afford_affordance_hierarchy_core
  PRIVATE AFFORD_EMBODIMENT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/embodiments"
          AFFORD_HIERARCHY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/hierarchy.yaml")

add_library(afford_affordance_hierarchy_dds STATIC src/affordance_messages.cpp src/hierarchy_node.cpp)
target_link_libraries(afford_affordance_hierarchy_dds PUBLIC afford_affordance_hierarchy_core afford_dds)

add_executable(afford_affordance_hierarchy src/hierarchy_main.cpp)
target_link_libraries(afford_affordance_hierarchy PRIVATE afford_affordance_hierarchy_dds)
