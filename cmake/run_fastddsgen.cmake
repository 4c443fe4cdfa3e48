# Runs fastddsgen on one IDL file and keeps only that file's own outputs.
#
# fastddsgen 2.3 also regenerates every included IDL next to the requested one; keeping those
# copies would define each included type twice in afford_idl. So each file is generated into a
# scratch directory and only <Name>.{h,cxx} and <Name>PubSubTypes.{h,cxx} are copied to
# OUT_DIR/<pkg>/msg/, mirroring the include paths the generated headers use
# ("builtin_interfaces/msg/Time.h").
#
# Inputs: FASTDDSGEN, IDL_ROOT, IDL_FILE (relative to IDL_ROOT), OUT_DIR, SCRATCH_DIR.
get_filename_component(name "${IDL_FILE}" NAME_WE)
get_filename_component(rel_dir "${IDL_FILE}" DIRECTORY)
set(scratch "${SCRATCH_DIR}/${rel_dir}/${name}")
file(REMOVE_RECURSE "${scratch}")
file(MAKE_DIRECTORY "${scratch}" "${OUT_DIR}/${rel_dir}")
# fastddsgen is a short-lived JVM: the client compiler alone and the serial collector start it
# faster (about 25 % less per file, measured), and the build runs it once per IDL file.
set(ENV{JAVA_TOOL_OPTIONS} "-XX:TieredStopAtLevel=1 -XX:+UseSerialGC -Xshare:auto")
# fastddsgen writes its preprocessed input to <temp dir>/<Name>.cc, /tmp/ unless told: two builds
# on one machine (or another project's) generating a Quaternion.idl at once would read each
# other's half-written file. The per-file scratch directory is this run's alone (the trailing
# slash matters: fastddsgen appends the file name to it as is).
execute_process(
  COMMAND "${FASTDDSGEN}" -typeros2 -cs -replace -I "${IDL_ROOT}" -d "${scratch}" -t "${scratch}/"
          "${IDL_ROOT}/${IDL_FILE}"
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
string(REGEX REPLACE "Picked up JAVA_TOOL_OPTIONS:[^\n]*\n" "" output "${output}")
if(NOT result EQUAL 0)
  message(FATAL_ERROR "fastddsgen failed on ${IDL_ROOT}/${IDL_FILE} (exit ${result}):\n${output}")
endif()
foreach(suffix ".h" ".cxx" "PubSubTypes.h" "PubSubTypes.cxx")
  if(NOT EXISTS "${scratch}/${name}${suffix}")
    message(FATAL_ERROR "fastddsgen did not produce ${name}${suffix} for ${IDL_FILE}:\n${output}")
  endif()
  # The copy must end up newer than the guarded IDL this rule depends on, or make would run
  # the rule again on every build (copy_if_different alone keeps an old timestamp).
  execute_process(COMMAND "${CMAKE_COMMAND}" -E copy_if_different
                          "${scratch}/${name}${suffix}" "${OUT_DIR}/${rel_dir}/${name}${suffix}")
  file(TOUCH_NOCREATE "${OUT_DIR}/${rel_dir}/${name}${suffix}")
endforeach()
