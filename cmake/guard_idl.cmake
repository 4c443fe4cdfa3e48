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
  # Field names that are keywords of IDL 4 but not of rosidl's IDL (control_msgs's `component`)
  # are escaped with a leading underscore, which IDL compilers drop from the generated names.
  string(REGEX REPLACE "([ \t])(component);" "\\1_\\2;" content "${content}")
  # An action (pkg/action/A.idl) holds A_Goal, A_Result and A_Feedback, the form rosidl takes;
  # rosidl derives the types the action puts on the wire from them, and so does this copy: the
  # requests and replies of its send_goal and get_result services and its feedback message, as
  # rosidl_parser.definition.Action defines them.
  if(idl MATCHES "^([^/]+)/action/([^/]+)\\.idl$")
    set(pkg "${CMAKE_MATCH_1}")
    set(a "${CMAKE_MATCH_2}")
    string(APPEND content "
#include \"builtin_interfaces/msg/Time.idl\"
#include \"unique_identifier_msgs/msg/UUID.idl\"
module ${pkg} {
  module action {
    struct ${a}_SendGoal_Request {
      unique_identifier_msgs::msg::UUID goal_id;
      ${pkg}::action::${a}_Goal goal;
    };
    struct ${a}_SendGoal_Response {
      boolean accepted;
      builtin_interfaces::msg::Time stamp;
    };
    struct ${a}_GetResult_Request {
      unique_identifier_msgs::msg::UUID goal_id;
    };
    struct ${a}_GetResult_Response {
      int8 status;
      ${pkg}::action::${a}_Result result;
    };
    struct ${a}_FeedbackMessage {
      unique_identifier_msgs::msg::UUID goal_id;
      ${pkg}::action::${a}_Feedback feedback;
    };
  };
};
")
  endif()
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
