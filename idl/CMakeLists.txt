# afford_idl: the C++ types and Fast DDS type supports generated from every IDL file here.
# Generated code lives in the build tree only (${AFFORD_IDL_GEN_DIR}); nothing is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)

file(GLOB_RECURSE idl_files RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/*.idl")
list(SORT idl_files)
set(AFFORD_IDL_GEN_DIR "${CMAKE_BINARY_DIR}/generated/idl")
set(guarded_root "${CMAKE_BINARY_DIR}/generated/guarded_idl")
set(guarded_files "")
foreach(idl ${idl_files})
  list(APPEND guarded_files "${guarded_root}/${idl}")
endforeach()
add_custom_command(
  OUTPUT ${guarded_files}
  COMMAND "${CMAKE_COMMAND}" -DIDL_ROOT=${CMAKE_CURRENT_SOURCE_DIR} -DOUT_ROOT=${guarded_root}
          "-DIDL_FILES=${idl_files}" -P "${PROJECT_SOURCE_DIR}/cmake/guard_idl.cmake"
  DEPENDS ${idl_files} "${PROJECT_SOURCE_DIR}/cmake/guard_idl.cmake"
  COMMENT "Adding include guards to the IDL for fastddsgen"
  VERBATIM)
add_custom_target(afford_idl_guarded DEPENDS ${guarded_files})
# AFFORD_IDL_PREGENERATED: the generated/idl directory of another build tree of the same sources
# (launch_scripts/sanitize.sh passes the main tree's), compiled here instead of running fastddsgen
# again.
set(AFFORD_IDL_PREGENERATED "" CACHE PATH "generated/idl of another build tree of these IDL files, reused as is")
set(generated_sources "")
if(AFFORD_IDL_PREGENERATED)
  set(AFFORD_IDL_GEN_DIR "${AFFORD_IDL_PREGENERATED}")
  foreach(idl ${idl_files})
    string(REGEX REPLACE "\\.idl$" "" stem "${idl}")
    foreach(suffix ".h" ".cxx" "PubSubTypes.h" "PubSubTypes.cxx")
      if(NOT EXISTS "${AFFORD_IDL_GEN_DIR}/${stem}${suffix}")
        message(FATAL_ERROR "AFFORD_IDL_PREGENERATED=${AFFORD_IDL_PREGENERATED}: no ${stem}${suffix} there "
                            "(build that tree first, or leave AFFORD_IDL_PREGENERATED empty to generate here)")
      endif()
    endforeach()
    list(APPEND generated_sources "${AFFORD_IDL_GEN_DIR}/${stem}.cxx" "${AFFORD_IDL_GEN_DIR}/${stem}PubSubTypes.cxx")
  endforeach()
else()
  set(generated_outputs "")
  foreach(idl ${idl_files})
    string(REGEX REPLACE "\\.idl$" "" stem "${idl}")
    set(out "${AFFORD_IDL_GEN_DIR}/${stem}")
    list(APPEND generated_outputs "${out}.h" "${out}.cxx" "${out}PubSubTypes.h" "${out}PubSubTypes.cxx")
    list(APPEND generated_sources "${out}.cxx" "${out}PubSubTypes.cxx")
  endforeach()
  # One fastddsgen run for every file (one JVM start, not one per file). The generated code of
  # a file depends on every IDL it includes, so any IDL change regenerates all of it (18 s).
  add_custom_command(
    OUTPUT ${generated_outputs}
    COMMAND "${CMAKE_COMMAND}" -DFASTDDSGEN=${FASTDDSGEN}
            -DIDL_ROOT=${guarded_root} "-DIDL_FILES=${idl_files}"
            -DOUT_DIR=${AFFORD_IDL_GEN_DIR} -DSCRATCH_DIR=${CMAKE_BINARY_DIR}/generated/scratch
            -P "${PROJECT_SOURCE_DIR}/cmake/run_fastddsgen.cmake"
    DEPENDS ${guarded_files} "${PROJECT_SOURCE_DIR}/cmake/run_fastddsgen.cmake"
    COMMENT "fastddsgen: ${CMAKE_CURRENT_SOURCE_DIR}/**/*.idl"
    VERBATIM)
endif()

add_library(afford_idl STATIC ${generated_sources})
target_include_directories(afford_idl SYSTEM PUBLIC "${AFFORD_IDL_GEN_DIR}")
target_link_libraries(afford_idl PUBLIC fastrtps fastcdr)
# Generated code is not ours to keep warning-clean.
target_compile_options(afford_idl PRIVATE -w)
# Compiled in batches: each generated file is small, and parsing Fast DDS's headers for each of
# the 112 alone took most of afford_idl's compile time.
set_target_properties(afford_idl PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 16)
# The guard rule's outputs feed every fastddsgen rule of afford_idl; building the guarded copy
# first keeps two targets from running that rule at once (CMake runs a custom command in each
# target that depends on its outputs).
add_dependencies(afford_idl afford_idl_guarded)
set_target_properties(afford_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The list of IDL files, for the conformance tests that iterate over every type.
set(AFFORD_IDL_FILES ${idl_files} PARENT_SCOPE)
# The include-guarded copy, for other IDL compilers (Cyclone's idlc in tests/interop).
set(AFFORD_GUARDED_IDL_ROOT "${guarded_root}" PARENT_SCOPE)
