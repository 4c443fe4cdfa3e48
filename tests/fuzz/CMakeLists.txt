# libFuzzer targets (AFFORD_FUZZ=ON, clang): one binary per parser, each a ctest (label fuzz)
# fuzzing for AFFORD_FUZZ_SECONDS from the seed corpus that afford_fuzz_seeds writes (fixture
# Fuzz.Seeds) into the build tree. launch_scripts/sanitize.sh configures and runs them.
set(AFFORD_FUZZ_SECONDS 30 CACHE STRING "How long each fuzz target runs in ctest [s]")
set(fuzz_dir "${CMAKE_BINARY_DIR}/fuzz")
set(fuzz_libs afford_scene_source_core afford_common_pcl afford_dds afford_demonstration_learning_core
              afford_reachability_core opencv_imgcodecs)

add_executable(afford_fuzz_seeds make_seeds.cpp)
target_link_libraries(afford_fuzz_seeds PRIVATE ${fuzz_libs})
add_dependencies(afford_tests afford_fuzz_seeds)
add_test(NAME Fuzz.Seeds COMMAND afford_fuzz_seeds "${fuzz_dir}/seeds")
set_tests_properties(Fuzz.Seeds PROPERTIES LABELS fuzz FIXTURES_SETUP afford_fuzz_seeds)

foreach(target pcd ply depth_image point_cloud2 yaml stability_map demonstrations)
  add_executable(fuzz_${target} fuzz_targets.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE AFFORD_FUZZ_TARGET="${target}")
  target_link_libraries(fuzz_${target} PRIVATE ${fuzz_libs})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(afford_tests fuzz_${target})
  add_test(NAME Fuzz.${target}
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh" $<TARGET_FILE:fuzz_${target}> "${fuzz_dir}/seeds/${target}"
                   "${fuzz_dir}/corpus/${target}" "${fuzz_dir}/artifacts" ${AFFORD_FUZZ_SECONDS})
  set_tests_properties(Fuzz.${target} PROPERTIES LABELS fuzz FIXTURES_REQUIRED afford_fuzz_seeds
                       TIMEOUT 3600)
endforeach()
