# Precompiled headers for every C++ target (GCC): the third-party headers of cmake/afford_pch.hpp
# (and, for the targets that link Fast DDS, cmake/afford_pch_dds.hpp) parsed twice per build
# instead of once in each of the ~190 translation units.
#
# GCC uses a precompiled header only when it was built with the same code-generation flags and
# with the same definitions of every macro its headers test. So, while it is on:
#  - libraries and executables share one code model, -fPIC (PIC code links into the PIE
#    executables Debian's GCC makes by default), instead of -fPIC for one and -fPIE for the other;
#  - the definitions that the packages' CMake targets give only to their users (Fast DDS's
#    TINYXML2_IMPORT and FOONATHAN_MEMORY, spdlog's and fmt's shared-library macros, PCL's
#    DISABLE_* and Boost linkage) are given to every target, and so are the include paths of
#    the header's packages (a target whose header were refused would still compile).
# Our own definitions (AFFORD_SOURCE_DIR and the like) are no concern: no precompiled header
# tests them. afford_pch_apply() is called after every target exists.
option(AFFORD_PCH "Precompile the common third-party headers once for all targets (GCC only)" ON)
set(AFFORD_PCH_ENABLED OFF)
if(AFFORD_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT AFFORD_SANITIZE AND NOT AFFORD_FUZZ)
  set(AFFORD_PCH_ENABLED ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE OFF)
  add_compile_options(-fPIC)
  add_compile_definitions(
    FOONATHAN_MEMORY=1 TINYXML2_IMPORT
    SPDLOG_COMPILED_LIB SPDLOG_FMT_EXTERNAL SPDLOG_SHARED_LIB FMT_SHARED
    BOOST_ALL_NO_LIB BOOST_DATE_TIME_DYN_LINK BOOST_FILESYSTEM_DYN_LINK BOOST_IOSTREAMS_DYN_LINK
    BOOST_SERIALIZATION_DYN_LINK BOOST_SYSTEM_DYN_LINK)
  add_definitions(${PCL_DEFINITIONS})
  include_directories(SYSTEM ${PCL_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
endif()

# Every target under `dir`, recursively (afford_pch_apply picks the C++ ones).
function(afford_pch_targets dir out)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(sub ${subdirs})
    afford_pch_targets("${sub}" more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

# Whether `target` links Fast DDS, directly or through our libraries.
function(afford_links_dds target out)
  get_target_property(libs ${target} LINK_LIBRARIES)
  set(result OFF)
  foreach(lib ${libs})
    if(lib STREQUAL "fastrtps")
      set(result ON)
    elseif(TARGET ${lib} AND lib MATCHES "^afford_")
      afford_links_dds(${lib} sub)
      if(sub)
        set(result ON)
      endif()
    endif()
    if(result)
      break()
    endif()
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

function(afford_pch_apply)
  if(NOT AFFORD_PCH_ENABLED)
    return()
  endif()
  # The packages' include paths and definitions (PCL's as afford_common_pcl takes them).
  add_library(afford_pch OBJECT "${PROJECT_SOURCE_DIR}/cmake/afford_pch.cpp")
  target_link_libraries(afford_pch PRIVATE Eigen3::Eigen spdlog::spdlog yaml-cpp)
  target_precompile_headers(afford_pch PRIVATE "${PROJECT_SOURCE_DIR}/cmake/afford_pch.hpp")
  add_library(afford_pch_dds OBJECT "${PROJECT_SOURCE_DIR}/cmake/afford_pch.cpp")
  target_link_libraries(afford_pch_dds PRIVATE Eigen3::Eigen spdlog::spdlog yaml-cpp fastrtps fastcdr)
  target_precompile_headers(afford_pch_dds PRIVATE "${PROJECT_SOURCE_DIR}/cmake/afford_pch_dds.hpp")
  afford_pch_targets("${PROJECT_SOURCE_DIR}" targets)
  set(plain 0)
  set(dds 0)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(t MATCHES "^afford_pch" OR NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      continue()
    endif()
    get_target_property(sources ${t} SOURCES)
    set(cxx OFF)
    foreach(s ${sources})
      if(s MATCHES "\\.(cpp|cxx|cc)$")
        set(cxx ON)
      endif()
    endforeach()
    if(NOT cxx)
      continue()
    endif()
    afford_links_dds(${t} with_dds)
    if(with_dds)
      target_precompile_headers(${t} REUSE_FROM afford_pch_dds)
      math(EXPR dds "${dds} + 1")
    else()
      target_precompile_headers(${t} REUSE_FROM afford_pch)
      math(EXPR plain "${plain} + 1")
    endif()
  endforeach()
  message(STATUS "afford: precompiled headers for ${plain} targets and, with Fast DDS's, ${dds} more "
                 "(AFFORD_PCH=OFF builds without)")
endfunction()
