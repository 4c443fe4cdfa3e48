# Copies the IDL tree with include guards around each file.
#
# ROS 2 IDL (what rosidl emits and parses) includes every type a message uses and has no
# include guards, so a type reached along two include paths (Marker -> Header -> Time and
# Marker -> Duration ...) is seen twice by fastddsgen's C preprocessor, which then reports
# "already defined". The committed files stay exactly ROS 2-shaped; only this build-tree copy,
# which fastddsgen reads, gets the guards.
#
# Inputs: IDL_ROOT, OUT_ROOT, IDL_FILES (;-separated, relative to IDL_ROOT).
foreach(idl ${IDL_FILES})
  file(READ "${IDL_ROOT}/${idl}" content)
  string(MAKE_C_IDENTIFIER "AFFORD_IDL_GUARD_${idl}" guard)
  string(TOUPPER "${guard}" guard)
  set(guarded "#ifndef ${guard}\n#define ${guard}\n${content}\n#endif  // ${guard}\n")
  set(out "${OUT_ROOT}/${idl}")
  if(EXISTS "${out}")
    file(READ "${out}" old)
    if(old STREQUAL guarded)
      continue()  # unchanged: keep the timestamp, so nothing downstream regenerates
    endif()
  endif()
  file(WRITE "${out}" "${guarded}")
endforeach()
