# Reliability (ctest -L reliability): faults injected by SIGKILL and restart, and a soak at 30 Hz.
afford_pipeline_test(Reliability.KillAndRestart
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh" "${CMAKE_BINARY_DIR}/bin" "${CMAKE_BINARY_DIR}/reliability/fault"
  PROPERTIES LABELS reliability TIMEOUT 900 RUN_SERIAL TRUE)
# Both run the whole split pipeline: one at a time, and alone with the other pipelines of the suite.
afford_pipeline_test(Reliability.Soak30Hz
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/soak_test.sh" "${CMAKE_BINARY_DIR}/bin" "${CMAKE_BINARY_DIR}/reliability/soak"
  PROPERTIES LABELS reliability TIMEOUT 900 RUN_SERIAL TRUE)
