# Reliability (ctest -L reliability): faults injected by SIGKILL and restart, and a soak at 30 Hz.
add_test(NAME Reliability.KillAndRestart
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/fault_test.sh" "${CMAKE_BINARY_DIR}/bin" "${CMAKE_BINARY_DIR}/reliability/fault")
add_test(NAME Reliability.Soak30Hz
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/soak_test.sh" "${CMAKE_BINARY_DIR}/bin" "${CMAKE_BINARY_DIR}/reliability/soak")
# Both run the whole split pipeline: one at a time, and alone with the other pipelines of the suite.
set_tests_properties(Reliability.KillAndRestart Reliability.Soak30Hz PROPERTIES LABELS reliability TIMEOUT 900
                     RUN_SERIAL TRUE ENVIRONMENT "AFFORD_QOS_FILE=${AFFORD_QOS_FILE}")
