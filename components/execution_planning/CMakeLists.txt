# Execution planning: from a task to end-effector targets and a reach request.
afford_add_component(execution_planning
  CORE src/selection.cpp src/labels.cpp src/task_tracker.cpp
  CORE_PUBLIC afford_common
  CORE_PRIVATE yaml-cpp
  DDS src/execution_messages.cpp src/execution_planning_node.cpp
  MAIN src/execution_planning_main.cpp)
# The labels a task may ask for come from the hierarchy's shipped rule set (a file, not its code).
target_compile_definitions(afford_execution_planning_core PRIVATE
  AFFORD_HIERARCHY_FILE="${PROJECT_SOURCE_DIR}/components/affordance_hierarchy/hierarchy.yaml")
