# Affordance hierarchy: embodiments, decision functions, primitive and pair
# properties. No PCL: it sees primitives as afford/domain/primitive.hpp gives them.
afford_add_component(affordance_hierarchy
  CORE src/embodiment.cpp src/properties.cpp src/hierarchy.cpp src/extraction.cpp src/compiled.cpp src/rules.cpp
       src/actions.cpp
  CORE_PUBLIC afford_common
  CORE_PRIVATE yaml-cpp
  DDS src/affordance_messages.cpp src/hierarchy_node.cpp
  MAIN src/hierarchy_main.cpp)
target_compile_definitions(afford_affordance_hierarchy_core
  PRIVATE AFFORD_EMBODIMENT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/embodiments"
          AFFORD_HIERARCHY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/hierarchy.yaml")
