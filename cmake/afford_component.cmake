# afford_add_test(NAME <name> LABEL <component> SOURCES <files...> LIBS <targets...>
#                 [FIXTURES_REQUIRED <fixture>])
# One GoogleTest executable whose cases ctest discovers one by one, all carrying the
# component's LABEL so `ctest -L <component>` runs that component's tests.
function(afford_add_test)
  cmake_parse_arguments(T "" "NAME;LABEL;FIXTURES_REQUIRED" "SOURCES;LIBS" ${ARGN})
  set(extra "")
  if(T_FIXTURES_REQUIRED)
    list(APPEND extra FIXTURES_REQUIRED ${T_FIXTURES_REQUIRED})
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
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
