# Runs fastddsgen once on every IDL file and lays its outputs out by package.
#
# fastddsgen 2.3 writes every output flat into one directory, and regenerates each included IDL
# next to the one that includes it; the type names of ROS 2's packages are unique, so one run
# on all files gives one <Name>.{h,cxx} and <Name>PubSubTypes.{h,cxx} per file. They are copied
# to OUT_DIR/<pkg>/msg/, mirroring the include paths the generated headers use
# ("builtin_interfaces/msg/Time.h"). One JVM for all files: about 18 s of one core for the 41
# files, where a run per file took 3-4 s each.
#
# Inputs: FASTDDSGEN, IDL_ROOT, IDL_FILES (relative to IDL_ROOT, a ;-list), OUT_DIR, SCRATCH_DIR.
cmake_policy(SET CMP0057 NEW)
set(scratch "${SCRATCH_DIR}/all")
file(REMOVE_RECURSE "${scratch}")
file(MAKE_DIRECTORY "${scratch}")
set(inputs "")
set(seen_names "")
foreach(idl ${IDL_FILES})
  get_filename_component(name "${idl}" NAME_WE)
  if(name IN_LIST seen_names)
    message(FATAL_ERROR "two IDL files named ${name}.idl: fastddsgen writes both to one ${name}.h")
  endif()
  list(APPEND seen_names "${name}")
  list(APPEND inputs "${IDL_ROOT}/${idl}")
endforeach()
# A short-lived JVM: the client compiler alone and the serial collector start it faster.
set(ENV{JAVA_TOOL_OPTIONS} "-XX:TieredStopAtLevel=1 -XX:+UseSerialGC -Xshare:auto")
# fastddsgen writes its preprocessed input to <temp dir>/<Name>.cc, /tmp/ unless told: two builds
# on one machine (or another project's) generating a Quaternion.idl at once would read each
# other's half-written file. The scratch directory is this build's alone (the trailing slash
# matters: fastddsgen appends the file name to it as is).
execute_process(
  COMMAND "${FASTDDSGEN}" -typeros2 -cs -replace -I "${IDL_ROOT}" -d "${scratch}" -t "${scratch}/"
          ${inputs}
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
string(REGEX REPLACE "Picked up JAVA_TOOL_OPTIONS:[^\n]*\n" "" output "${output}")
if(NOT result EQUAL 0)
  message(FATAL_ERROR "fastddsgen failed on the IDL files of ${IDL_ROOT} (exit ${result}):\n${output}")
endif()
foreach(idl ${IDL_FILES})
  get_filename_component(name "${idl}" NAME_WE)
  get_filename_component(rel_dir "${idl}" DIRECTORY)
  file(MAKE_DIRECTORY "${OUT_DIR}/${rel_dir}")
  foreach(suffix ".h" ".cxx" "PubSubTypes.h" "PubSubTypes.cxx")
    if(NOT EXISTS "${scratch}/${name}${suffix}")
      message(FATAL_ERROR "fastddsgen did not produce ${name}${suffix} for ${IDL_ROOT}/${idl}:\n${output}")
    endif()
    # The copy must end up newer than the guarded IDL this rule depends on, or the build would
    # run the rule again every time (copy_if_different alone keeps an old timestamp).
    execute_process(COMMAND "${CMAKE_COMMAND}" -E copy_if_different
                            "${scratch}/${name}${suffix}" "${OUT_DIR}/${rel_dir}/${name}${suffix}")
    file(TOUCH_NOCREATE "${OUT_DIR}/${rel_dir}/${name}${suffix}")
  endforeach()
endforeach()
