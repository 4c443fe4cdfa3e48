# DDS Security (ctest -L security): keystores made by launch_scripts/security.sh in the build tree
# (fixture Security.Keystores), then the access tests and the pipeline run with security on.
set(security_dir "${CMAKE_BINARY_DIR}/security")
set(keystore "${security_dir}/keystore")
set(foreign_keystore "${security_dir}/foreign_keystore")
add_test(NAME Security.Keystores
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/make_test_keystores.sh" "${PROJECT_SOURCE_DIR}/launch_scripts/security.sh"
                 "${keystore}" "${foreign_keystore}")
set_tests_properties(Security.Keystores PROPERTIES LABELS security FIXTURES_SETUP afford_keystores)

afford_add_test(NAME test_security LABEL security
  SOURCES test_security.cpp
  LIBS afford_dds
  FIXTURES_REQUIRED afford_keystores)
target_compile_definitions(test_security PRIVATE AFFORD_TEST_KEYSTORE="${keystore}"
                                                 AFFORD_SECURITY_SH="${PROJECT_SOURCE_DIR}/launch_scripts/security.sh"
                                                 AFFORD_TEST_FOREIGN_KEYSTORE="${foreign_keystore}")

afford_pipeline_test(Security.PipelineRunsSecured
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/secure_pipeline_test.sh" "${CMAKE_BINARY_DIR}/bin" "${keystore}"
          "${security_dir}/pipeline"
  FIXTURES afford_keystores
  # Alone: nine secured participants authenticate each other pairwise at start, CPU-heavy work
  # that another heavy test beside it on two cores would slow several times over.
  PROPERTIES LABELS security TIMEOUT 600 RUN_SERIAL TRUE)

# Hostile input against the split pipeline: afford_hostile_peer replays an audit's findings (greedy
# reach requests, clouds of 20 003 and 200 003 fields, a stranger's camera pose, megabyte strings,
# a forged log line, an outsized cloud); then a valid task must still be planned.
add_executable(afford_hostile_peer hostile_peer.cpp)
target_link_libraries(afford_hostile_peer PRIVATE afford_dds)
target_include_directories(afford_hostile_peer PRIVATE "${PROJECT_SOURCE_DIR}/tests/support")
set_target_properties(afford_hostile_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests")
afford_pipeline_test(Security.HostilePeerIsRefusedAndSurvived
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/hostile_peer_test.sh" "${CMAKE_BINARY_DIR}/bin" "${CMAKE_BINARY_DIR}/tests"
          "${security_dir}/hostile"
  # Alone: it measures the components' memory, and runs the whole split pipeline.
  PROPERTIES LABELS security TIMEOUT 600 RUN_SERIAL TRUE)
