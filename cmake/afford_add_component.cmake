# afford_add_component(<name>
#     [CORE <sources...>] [CORE_PUBLIC <libs...>] [CORE_PRIVATE <libs...>]
#     [DDS <sources...>] [DDS_PUBLIC <libs...>] [DDS_PRIVATE <libs...>]
#     [MAIN <source>] [MAIN_LIBS <libs...>])
# The three targets of a component (DESIGN.md "Layout"): afford_<name>_core, the algorithm
# (STATIC, its include/ public, no DDS); afford_<name>_dds, the node (STATIC, the core and afford_dds
# linked publicly; it carries include/ when there is no core); and the afford_<name> executable
# from MAIN, linking the node (or the core when there is none) and MAIN_LIBS. A component may
# lack a core (nothing but a node) or a node.
#
# afford_check_components(), called once every target exists, fails the configure step when
#   - a component's _core library links DDS (afford_dds, afford_idl, fastrtps, fastcdr), directly
#     or through what it links: DDS appears only in _dds targets (style rule 1);
#   - a component's target links another component's _core or _dds library, directly or
#     through what it links: components meet only on topics (style rule 9). Only the tools in
#     tools/ compose several.
# A target_link_libraries() after afford_add_component() is checked too.

set(AFFORD_DDS_LIBRARIES afford_dds afford_idl fastrtps fastcdr)

function(afford_add_component name)
  cmake_parse_arguments(C "" "MAIN" "CORE;CORE_PUBLIC;CORE_PRIVATE;DDS;DDS_PUBLIC;DDS_PRIVATE;MAIN_LIBS" ${ARGN})
  if(C_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "afford_add_component(${name}): unknown arguments ${C_UNPARSED_ARGUMENTS}")
  endif()
  set(node_links afford_dds)
  set(main_links ${C_MAIN_LIBS})
  if(C_CORE)
    add_library(afford_${name}_core STATIC ${C_CORE})
    target_include_directories(afford_${name}_core PUBLIC include)
    target_link_libraries(afford_${name}_core PUBLIC ${C_CORE_PUBLIC} PRIVATE ${C_CORE_PRIVATE})
    list(PREPEND node_links afford_${name}_core)
    list(PREPEND main_links afford_${name}_core)
  endif()
  if(C_DDS)
    add_library(afford_${name}_dds STATIC ${C_DDS})
    if(NOT C_CORE)
      target_include_directories(afford_${name}_dds PUBLIC include)
    endif()
    target_link_libraries(afford_${name}_dds PUBLIC ${node_links} ${C_DDS_PUBLIC} PRIVATE ${C_DDS_PRIVATE})
    list(PREPEND main_links afford_${name}_dds)
  endif()
  if(C_MAIN)
    add_executable(afford_${name} ${C_MAIN})
    target_link_libraries(afford_${name} PRIVATE ${main_links})
  endif()
  set_property(GLOBAL APPEND PROPERTY AFFORD_COMPONENTS ${name})
endfunction()

# The targets `target` links, directly and through what they link, in `out`.
function(afford_linked_targets target out)
  set(seen "")
  set(queue ${target})
  while(queue)
    list(POP_FRONT queue t)
    foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libs ${t} ${property})
      if(NOT libs)
        continue()
      endif()
      foreach(lib IN LISTS libs)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
        if(lib MATCHES "^\\$<" OR lib IN_LIST seen)
          continue()
        endif()
        list(APPEND seen ${lib})
        if(TARGET ${lib})
          get_target_property(imported ${lib} IMPORTED)
          if(NOT imported)
            list(APPEND queue ${lib})
          endif()
        endif()
      endforeach()
    endforeach()
  endwhile()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

function(afford_check_components)
  get_property(components GLOBAL PROPERTY AFFORD_COMPONENTS)
  set(faults "")
  foreach(name IN LISTS components)
    foreach(kind core dds exe)
      set(target afford_${name}_${kind})
      if(kind STREQUAL "exe")
        set(target afford_${name})
      endif()
      if(NOT TARGET ${target})
        continue()
      endif()
      afford_linked_targets(${target} linked)
      foreach(lib IN LISTS linked)
        if(kind STREQUAL "core" AND lib IN_LIST AFFORD_DDS_LIBRARIES)
          list(APPEND faults "${target} links ${lib}: a _core library has no DDS (DESIGN.md style rule 1); move the DDS code into afford_${name}_dds")
        endif()
        if(lib MATCHES "^afford_(.+)_(core|dds)$")
          set(other ${CMAKE_MATCH_1})
          if(NOT other STREQUAL name AND other IN_LIST components)
            list(APPEND faults "${target} links ${lib}: components meet only on topics (DESIGN.md style rule 9); share the code through common/ or compose them in tools/")
          endif()
        endif()
      endforeach()
    endforeach()
  endforeach()
  if(faults)
    list(JOIN faults "\n  " text)
    message(FATAL_ERROR "component link check:\n  ${text}")
  endif()
endfunction()
