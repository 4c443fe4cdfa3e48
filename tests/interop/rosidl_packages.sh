#!/usr/bin/env bash
# ctest Interop.AffordMsgsBuildWithRosidlGenerateInterfaces: afford_msgs as a ROS 2 package, built by
# ROS 2's own rosidl_generate_interfaces (Debian's rosidl-cmake, rosidl-generator-c-cpp, ament-cmake):
#  1. the ROS 2 packages afford_msgs depends on (builtin_interfaces, std_msgs, geometry_msgs,
#     trajectory_msgs), and those of the other interfaces afford speaks (unique_identifier_msgs,
#     action_msgs with its service, sensor_msgs, tf2_msgs, control_msgs with the action
#     FollowJointTrajectory), made here from afford's copies of their IDL (a ROS 2 install has
#     them): each copy builds with rosidl_generate_interfaces as it stands;
#  2. ros2/afford_msgs (committed CMakeLists.txt and package.xml) with idl/afford_msgs/msg/*.idl
#     copied in unchanged: the C and C++ types and both introspection type supports;
#  3. ros2/afford_msgs_consumer, a C++ program using the generated types' fields and constants.
# Usage: rosidl_packages.sh IDL_DIR ROS2_DIR WORK_DIR   (ctest passes them)
set -euo pipefail
idl="$1"; ros2="$2"; work="$3"
# ament and rosidl run Debian's python3 modules: not a pyenv or virtualenv interpreter.
export PATH="/usr/bin:$PATH"
python=/usr/bin/python3
# The dependency packages are built once into $work/deps and reused while their IDL, this script
# and the installed rosidl are unchanged (a stamp holds their hash); afford_msgs and its consumer,
# what the test is about, are built from scratch every run.
deps="$work/deps"
dependency_names=(builtin_interfaces std_msgs geometry_msgs trajectory_msgs unique_identifier_msgs action_msgs
                  sensor_msgs tf2_msgs control_msgs)
stamp_value=$( { cat "${BASH_SOURCE[0]}"; for p in "${dependency_names[@]}"; do
  cat "$idl/$p/"*/*.idl; done; dpkg-query -W rosidl-core librosidl-runtime-c-cpp-dev 2>/dev/null || true; } | sha256sum | cut -d' ' -f1)
reuse_deps=0
[[ -f "$deps/stamp" && "$(cat "$deps/stamp")" == "$stamp_value" ]] && reuse_deps=1
rm -rf "$work/src" "$work/build" "$work/install"
mkdir -p "$work/src" "$work/install"
(( reuse_deps )) || { rm -rf "$deps"; mkdir -p "$deps/src" "$deps/install"; }
export CMAKE_PREFIX_PATH="$work/install:$deps/install"

build() {  # build PACKAGE SOURCE_DIR [PREFIX]
  local prefix="${3:-$work}"
  echo "[rosidl] building $1"
  local started=$(date +%s)
  cmake -S "$2" -B "$prefix/build/$1" -DCMAKE_INSTALL_PREFIX="$prefix/install" -DPython3_EXECUTABLE=$python \
    -DBUILD_TESTING=OFF >"$prefix/$1.configure.log" 2>&1 || { cat "$prefix/$1.configure.log"; exit 1; }
  cmake --build "$prefix/build/$1" -j "${AFFORD_JOBS:-2}" >"$prefix/$1.build.log" 2>&1 || { tail -40 "$prefix/$1.build.log"; exit 1; }
  cmake --install "$prefix/build/$1" >/dev/null
  echo "[rosidl] built $1 in $(( $(date +%s) - started )) s"
}

# 1. Stand-ins for ROS 2's own interface packages, from afford's copies of them.
dependency_package() {  # dependency_package NAME DEPENDENCIES...
  local name="$1"; shift
  local dir="$deps/src/$name"
  local kind
  for kind in msg srv action; do
    [[ -d "$idl/$name/$kind" ]] && { mkdir -p "$dir/$kind"; cp "$idl/$name/$kind/"*.idl "$dir/$kind/"; }
  done
  local finds="" depends=""
  for d in "$@"; do finds+="find_package($d REQUIRED)"$'\n'; depends+="  <depend>$d</depend>"$'\n'; done
  cat >"$dir/CMakeLists.txt" <<CMAKE
cmake_minimum_required(VERSION 3.16)
project($name C CXX)
find_package(ament_cmake REQUIRED)
foreach(p rosidl_cmake rosidl_generator_c rosidl_generator_cpp rosidl_typesupport_introspection_c rosidl_typesupport_introspection_cpp)
  find_package(\${p} REQUIRED)
endforeach()
$finds
file(GLOB idl RELATIVE "\${CMAKE_CURRENT_SOURCE_DIR}" "\${CMAKE_CURRENT_SOURCE_DIR}/*/*.idl")
rosidl_generate_interfaces(\${PROJECT_NAME} \${idl} ${*:+DEPENDENCIES $*})
ament_package()
CMAKE
  cat >"$dir/package.xml" <<XML
<?xml version="1.0"?>
<package format="3">
  <name>$name</name><version>0.0.0</version><description>stand-in for ROS 2's $name</description>
  <maintainer email="afford@example.com">afford developers</maintainer><license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
$depends  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
XML
  build "$name" "$dir" "$deps"
}
if (( reuse_deps )); then
  echo "[rosidl] dependency packages reused from $deps (unchanged since they were built)"
else
  # In waves: the packages of a wave need only those of the waves before, and build side by side
  # (CMake's configure step, most of a package's time, is single-threaded).
  wave() {  # wave "NAME DEPENDENCIES..." ...
    local spec pids=() failed=0
    for spec in "$@"; do
      # shellcheck disable=SC2086
      dependency_package $spec &
      pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p" || failed=1; done
    (( failed == 0 )) || { echo "[rosidl] a dependency package failed to build (its log is above)"; exit 1; }
  }
  wave "builtin_interfaces" "unique_identifier_msgs"
  wave "std_msgs builtin_interfaces" "action_msgs builtin_interfaces unique_identifier_msgs"
  wave "geometry_msgs std_msgs"
  wave "trajectory_msgs builtin_interfaces std_msgs geometry_msgs" "sensor_msgs builtin_interfaces std_msgs geometry_msgs" \
       "tf2_msgs geometry_msgs"
  wave "control_msgs action_msgs builtin_interfaces std_msgs geometry_msgs trajectory_msgs"
  # What rosidl derived from control_msgs's action: the C++ types of its services and feedback.
  for t in follow_joint_trajectory; do
    [[ -f "$deps/install/include/control_msgs/control_msgs/action/$t.hpp" ]] ||
      { echo "control_msgs: no C++ header action/$t.hpp installed"; exit 1; }
  done
  echo "$stamp_value" >"$deps/stamp"
fi

# 2. afford_msgs exactly as the README tells a ROS 2 user to add it.
cp -r "$ros2/afford_msgs" "$work/src/afford_msgs"
mkdir -p "$work/src/afford_msgs/msg"
cp "$idl/afford_msgs/msg/"*.idl "$work/src/afford_msgs/msg/"
build afford_msgs "$work/src/afford_msgs"
count=$(find "$work/install/include" -path "*afford_msgs/msg/*.hpp" -not -path "*/detail/*" | wc -l)
expected=$(ls "$idl/afford_msgs/msg/"*.idl | wc -l)
echo "[rosidl] afford_msgs: $expected interfaces, $count C++ message headers installed"
[[ $count -eq $expected ]] || { echo "expected one C++ header per interface"; exit 1; }

# 3. A ROS 2-side C++ user of the generated types.
build afford_msgs_consumer "$ros2/afford_msgs_consumer"
output=$("$work/build/afford_msgs_consumer/afford_msgs_consumer")
echo "[rosidl] consumer: $output"
[[ "$output" == "plan ros2-node#1 status 0 points 2 bounded 2 state 1" ]] || { echo "unexpected consumer output"; exit 1; }
echo "[rosidl] afford_msgs builds with rosidl_generate_interfaces unchanged"
