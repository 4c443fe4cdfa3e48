#!/usr/bin/env bash
# Installs what afford needs from Debian 12's packages (only what is missing), then configures
# and builds it with 2 jobs. Sourced or run by run.sh and test.sh; safe to run again.
#
# Environment: AFFORD_BUILD_DIR (default: build), AFFORD_BUILD_TYPE (default: RelWithDebInfo),
#              AFFORD_JOBS (default: 2), AFFORD_SKIP_INSTALL=1 to skip the package step,
#              AFFORD_CMAKE_ARGS for more configure options (sanitize.sh builds its tree this way).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AFFORD_BUILD_DIR:-$root/build}"
build_type="${AFFORD_BUILD_TYPE:-RelWithDebInfo}"
jobs="${AFFORD_JOBS:-2}"

packages=(
  build-essential cmake pkg-config
  libfastrtps-dev fastddsgen fastdds-tools   # DDS, IDL code generation, `fastdds` CLI
  libeigen3-dev libpcl-dev libopencv-dev      # geometry, clouds, images
  liboctomap-dev                              # occupancy (perception -> reach planner)
  libyaml-cpp-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  libnanoflann-dev                            # kd-trees of hypothesis fusion
  liburdfdom-dev liborocos-kdl-dev libfcl-dev # robot model: URDF, kinematics, collision
  libompl-dev                                 # reach planner: sampling-based motion planning
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-rosidl                              # ROS 2's IDL parser, checks idl/ in the tests
  rosidl-core librosidl-runtime-c-cpp-dev     # rosidl_generate_interfaces builds afford_msgs (tests)
  cyclonedds-dev cyclonedds-tools             # the foreign-vendor ROS 2-style peer (tests), ddsperf
  iproute2 python3-matplotlib                 # simulated hosts (ip netns); latency.sh's plot
  openssl                                     # DDS Security keystores (security.sh)
  clang libclang-rt-dev                       # sanitizers and libFuzzer (sanitize.sh)
)

log() { printf '[setup] %s\n' "$*"; }

if [[ "${AFFORD_SKIP_INSTALL:-0}" != 1 ]]; then
  missing=()
  for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if ((${#missing[@]})); then
    if [[ $(id -u) -ne 0 ]]; then
      log "missing Debian packages: ${missing[*]}"
      log "run as root, or install them: sudo apt-get install ${missing[*]}"
      exit 1
    fi
    log "installing ${#missing[@]} Debian package(s): ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q --no-install-recommends "${missing[@]}"
  else
    log "all ${#packages[@]} Debian packages are installed"
  fi
fi

mkdir -p "$build_dir"
log "configuring $build_dir ($build_type${AFFORD_CMAKE_ARGS:+ ${AFFORD_CMAKE_ARGS}})"
read -r -a cmake_args <<<"${AFFORD_CMAKE_ARGS:-}"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" "${cmake_args[@]}" >"$build_dir/configure.log" 2>&1 ||
  { cat "$build_dir/configure.log"; exit 1; }
log "building with $jobs jobs (log: $build_dir/build.log)"
start=$(date +%s)
if ! cmake --build "$build_dir" -j "$jobs" >"$build_dir/build.log" 2>&1; then
  grep -E "error|Error" -A3 "$build_dir/build.log" | head -60
  log "build failed; the whole log is $build_dir/build.log"
  exit 1
fi
log "built in $(( $(date +%s) - start )) s; executables in $build_dir/bin"
