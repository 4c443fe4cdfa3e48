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
set(generated_sources "")
foreach(idl ${idl_files})
  get_filename_component(name "${idl}" NAME_WE)
  get_filename_component(rel_dir "${idl}" DIRECTORY)
  set(out "${AFFORD_IDL_GEN_DIR}/${rel_dir}/${name}")
  # The generated code of a file depends on every IDL it includes; depending on all IDL is
  # the simple, safe over-approximation (regeneration takes seconds).
  add_custom_command(
    OUTPUT "${out}.h" "${out}.cxx" "${out}PubSubTypes.h" "${out}PubSubTypes.cxx"
    COMMAND "${CMAKE_COMMAND}" -DFASTDDSGEN=${FASTDDSGEN}
            -DIDL_ROOT=${guarded_root} -DIDL_FILE=${idl}
            -DOUT_DIR=${AFFORD_IDL_GEN_DIR} -DSCRATCH_DIR=${CMAKE_BINARY_DIR}/generated/scratch
            -P "${PROJECT_SOURCE_DIR}/cmake/run_fastddsgen.cmake"
    DEPENDS ${guarded_files} "${PROJECT_SOURCE_DIR}/cmake/run_fastddsgen.cmake"
    COMMENT "fastddsgen ${idl}"
    VERBATIM)
  list(APPEND generated_sources "${out}.cxx" "${out}PubSubTypes.cxx")
endforeach()

add_library(afford_idl STATIC ${generated_sources})
target_include_directories(afford_idl SYSTEM PUBLIC "${AFFORD_IDL_GEN_DIR}")
target_link_libraries(afford_idl PUBLIC fastrtps fastcdr)
# Generated code is not ours to keep warning-clean.
target_compile_options(afford_idl PRIVATE -w)
# The guard rule's outputs feed every fastddsgen rule of afford_idl; building the guarded copy
# first keeps two targets from running that rule at once (CMake runs a custom command in each
# target that depends on its outputs).
add_dependencies(afford_idl afford_idl_guarded)
set_target_properties(afford_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The list of IDL files, for the conformance tests that iterate over every type.
set(AFFORD_IDL_FILES ${idl_files} PARENT_SCOPE)
# The include-guarded copy, for other IDL compilers (Cyclone's idlc in tests/interop).
set(AFFORD_GUARDED_IDL_ROOT "${guarded_root}" PARENT_SCOPE)
