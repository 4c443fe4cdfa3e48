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
      # Unchanged, but this rule only runs when an input is newer than the copies (an edited IDL
      # or script, a fresh checkout of an old build tree): left old, the copies would make it
      # run on every build. Touched, the fastddsgen rules run once; their copy_if_different
      # keeps the generated code's timestamps, so nothing is recompiled.
      file(TOUCH_NOCREATE "${out}")
      continue()
    endif()
  endif()
  file(WRITE "${out}" "${guarded}")
endforeach()
