cmake_minimum_required(VERSION 3.22)
# PCL's CMake config needs the C language enabled.
project(afford VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(AFFORD_BUILD_TESTS "Build the unit, integration and data tests" ON)
option(AFFORD_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)

# The portable build is the default (-O2 of RelWithDebInfo, baseline x86-64). AFFORD_NATIVE builds
# for this machine's CPU at -O3 (AVX2/AVX-512 where present); the binaries then run only on CPUs
# like it. Eigen's alignment stays at 16 bytes so that our objects keep the layout Debian's PCL
# and OMPL (built for baseline x86-64) were compiled against.
option(AFFORD_NATIVE "Build with -O3 -march=native (not portable to other CPUs)" OFF)
if(AFFORD_NATIVE)
  add_compile_options(-O3 -march=native)
  add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
endif()

option(AFFORD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (launch_scripts/sanitize.sh)" OFF)
option(AFFORD_FUZZ "Build the libFuzzer targets (clang; instruments the whole build for coverage)" OFF)

# Warnings on, for our code only (generated IDL code opts out in idl/CMakeLists.txt).
add_compile_options(-Wall -Wextra)

# Debug information: line tables (-g1) unless said otherwise. Backtraces, sanitizer reports and
# perf still name every function, file and line; full -g (variables and types, for stepping in
# gdb: -DAFFORD_DEBUG_INFO=2) makes each object several times larger and the build and its links
# slower, for what the suite and CI never use. 0 turns it off.
set(AFFORD_DEBUG_INFO 1 CACHE STRING "debug information level: 0 none, 1 line tables, 2 full (-g)")
set_property(CACHE AFFORD_DEBUG_INFO PROPERTY STRINGS 0 1 2)
if(NOT AFFORD_DEBUG_INFO MATCHES "^[012]$")
  message(FATAL_ERROR "AFFORD_DEBUG_INFO='${AFFORD_DEBUG_INFO}': expected 0, 1 or 2")
endif()
foreach(lang C CXX)
  foreach(config DEBUG RELWITHDEBINFO)
    string(REGEX REPLACE "(^| )-g[0-9]?( |$)" " " CMAKE_${lang}_FLAGS_${config} "${CMAKE_${lang}_FLAGS_${config}}")
  endforeach()
endforeach()
if(AFFORD_DEBUG_INFO STREQUAL "2")
  add_compile_options(-g)
elseif(AFFORD_DEBUG_INFO STREQUAL "1")
  add_compile_options(-g1)
endif()

# lld links the many test and tool executables in a fraction of GNU ld's time (each pulls in PCL,
# VTK's dependencies, Fast DDS, OMPL); GNU ld when lld is not installed.
option(AFFORD_USE_LLD "Link with lld when it is available" ON)
if(AFFORD_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" AFFORD_HAVE_LLD)
  if(AFFORD_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  else()
    message(STATUS "lld not found: linking with the default linker (apt-get install lld for faster links)")
  endif()
endif()

if(AFFORD_SANITIZE)
  # Every report is fatal (no recovery), so a test that triggers one fails.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # -O1, the sanitizers' usual level (after the build type's -O2, so it wins): it compiles faster
  # and keeps reports exact.
  add_compile_options(-O1)
  add_link_options(-fsanitize=address,undefined)
  # Eigen's fixed-size members need 16-byte alignment; glibc's and ASan's malloc give it, and this
  # keeps Eigen from over-aligning by hand in our code while Debian's PCL frees with plain free().
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(AFFORD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AFFORD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(nanoflann REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# Only the PCL modules we use: keeps link lines and configure time small.
find_package(PCL 1.12 REQUIRED COMPONENTS common io sample_consensus segmentation features search kdtree)
find_package(Threads REQUIRED)
find_package(octomap 1.9 REQUIRED)
# The robot model: URDF, kinematics and masses, collision geometry.
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(orocos_kdl 1.4 REQUIRED)
find_package(fcl 0.6 REQUIRED)
# The reach planner.
find_package(ompl 1.5 REQUIRED)
# KDL first among every executable's shared libraries: Debian's libompl exports its own instance
# of Eigen::JacobiSVD<MatrixXd>, built with another layout, and whichever library loads first
# wins the symbol — KDL's Levenberg-Marquardt IK then asserted inside Eigen (found in afford_eval,
# whose link line had OMPL before KDL). Flags come before the objects, so KDL is the first NEEDED.
find_library(AFFORD_KDL_LIBRARY NAMES orocos-kdl HINTS ${orocos_kdl_LIBRARY_DIRS} REQUIRED)
set(CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS} -Wl,--no-as-needed ${AFFORD_KDL_LIBRARY}")

# Where the tools find the QoS profiles and the real data by default.
set(AFFORD_QOS_FILE "${PROJECT_SOURCE_DIR}/qos/afford_qos.xml")
set(AFFORD_SOURCE_DIR "${PROJECT_SOURCE_DIR}")

include(cmake/afford_add_component.cmake)
include(cmake/afford_component.cmake)
include(cmake/afford_pch.cmake)

add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(components)
add_subdirectory(tools)

if(AFFORD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
  if(AFFORD_FUZZ)
    add_subdirectory(tests/fuzz)
  endif()
endif()
if(AFFORD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# Last, when every target exists: no component links DDS into its core or links another
# component, and the shared precompiled header.
afford_check_components()
afford_pch_apply()
