# A project of two stand-in components, "a" and "b", made by afford_add_component() and checked by
# afford_check_components(); CASE chooses how a's targets link (run_component_check.cmake).
cmake_minimum_required(VERSION 3.16)
project(component_check CXX)
include("${AFFORD_CMAKE_DIR}/afford_add_component.cmake")

# Stand-ins for the project's libraries, and one source file for every target.
file(WRITE "${CMAKE_BINARY_DIR}/unit.cpp" "int unit() { return 0; }\n")
file(WRITE "${CMAKE_BINARY_DIR}/main.cpp" "int main() { return 0; }\n")
set(unit "${CMAKE_BINARY_DIR}/unit.cpp")
set(main "${CMAKE_BINARY_DIR}/main.cpp")
add_library(afford_idl STATIC ${unit})
add_library(afford_dds STATIC ${unit})
target_link_libraries(afford_dds PUBLIC afford_idl)
add_library(afford_common STATIC ${unit})
add_library(helper STATIC ${unit})  # a library of no component

afford_add_component(b CORE ${unit} CORE_PUBLIC afford_common DDS ${unit} MAIN ${main})
if(CASE STREQUAL "good")
  afford_add_component(a CORE ${unit} CORE_PUBLIC afford_common helper DDS ${unit} MAIN ${main})
elseif(CASE STREQUAL "core_links_other_core")
  afford_add_component(a CORE ${unit} CORE_PUBLIC afford_common afford_b_core DDS ${unit} MAIN ${main})
elseif(CASE STREQUAL "node_links_other_node_later")
  afford_add_component(a CORE ${unit} DDS ${unit} MAIN ${main})
  target_link_libraries(afford_a_dds PRIVATE afford_b_dds)
elseif(CASE STREQUAL "core_links_dds_through_a_helper")
  target_link_libraries(helper PUBLIC afford_dds)
  afford_add_component(a CORE ${unit} CORE_PRIVATE helper DDS ${unit} MAIN ${main})
else()
  message(FATAL_ERROR "unknown CASE '${CASE}'")
endif()
afford_check_components()
