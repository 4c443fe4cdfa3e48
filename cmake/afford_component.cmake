# afford_add_test(NAME <name> LABEL <component> SOURCES <files...> LIBS <targets...>
#                 [INPUT] [FIXTURES_REQUIRED <fixture>])
# One GoogleTest executable whose cases ctest discovers one by one, all carrying the
# component's LABEL so `ctest -L <component>` runs that component's tests. INPUT marks a test of
# code that reads outside input (files, PointCloud2 and CDR, config, maps, snapshots, a node's
# inputs): with AFFORD_INPUT_TESTS_ONLY (the sanitizer stage) only those are defined. Every test
# executable is a dependency of the target afford_tests, so `--target afford_tests` builds what
# ctest runs and nothing else.
function(afford_add_test)
  cmake_parse_arguments(T "INPUT" "NAME;LABEL;FIXTURES_REQUIRED" "SOURCES;LIBS" ${ARGN})
  if(AFFORD_INPUT_TESTS_ONLY AND NOT T_INPUT)
    return()
  endif()
  set(extra "")
  if(T_FIXTURES_REQUIRED)
    list(APPEND extra FIXTURES_REQUIRED ${T_FIXTURES_REQUIRED})
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  add_dependencies(afford_tests ${T_NAME})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${T_NAME} PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
  target_compile_definitions(${T_NAME} PRIVATE
    AFFORD_SOURCE_DIR="${AFFORD_SOURCE_DIR}" AFFORD_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  gtest_discover_tests(${T_NAME}
    PROPERTIES LABELS ${T_LABEL}
    ENVIRONMENT "AFFORD_QOS_FILE=${AFFORD_QOS_FILE}" ${extra}
    DISCOVERY_TIMEOUT 60)
endfunction()
