# cmake -DCASE=<case> -DSOURCE=<tests/cmake/component_check> -DBINARY=<dir> -DAFFORD_CMAKE_DIR=<cmake/>
#       [-DEXPECT=<text>] -P run_component_check.cmake
# Configures the stand-in project of component_check/ for CASE. Without EXPECT the configure must
# succeed; with it, it must fail and say EXPECT.
file(REMOVE_RECURSE "${BINARY}")
execute_process(
  COMMAND "${CMAKE_COMMAND}" -S "${SOURCE}" -B "${BINARY}" -DCASE=${CASE} -DAFFORD_CMAKE_DIR=${AFFORD_CMAKE_DIR}
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE "${BINARY}")
set(text "${out}${err}")
if(NOT DEFINED EXPECT)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "case ${CASE}: the configure step failed, and it should have passed:\n${text}")
  endif()
  return()
endif()
if(result EQUAL 0)
  message(FATAL_ERROR "case ${CASE}: the configure step passed, and it should have refused '${EXPECT}':\n${text}")
endif()
string(FIND "${text}" "${EXPECT}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "case ${CASE}: the configure step failed without saying '${EXPECT}':\n${text}")
endif()
