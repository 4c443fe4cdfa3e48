# Execution planning: from a task to end-effector targets and a reach request.
add_library(afford_execution_planning_core STATIC src/selection.cpp src/labels.cpp)
target_include_directories(afford_execution_planning_core PUBLIC include)
target_link_libraries(afford_execution_planning_core PUBLIC afford_common PRIVATE yaml-cpp)
# The labels a task may ask for come from the hierarchy's shipped rule set (a file, not its code).
target_compile_definitions(afford_execution_planning_core PRIVATE
  AFFORD_HIERARCHY_FILE="${PROJECT_SOURCE_DIR}/components/affordance_hierarchy/hierarchy.yaml")

add_library(afford_execution_planning_dds STATIC src/execution_messages.cpp src/execution_planning_node.cpp)
target_link_libraries(afford_execution_planning_dds PUBLIC afford_execution_planning_core afford_dds)

add_executable(afford_execution_planning src/execution_planning_main.cpp)
target_link_libraries(afford_execution_planning PRIVATE afford_execution_planning_dds)
