#!/usr/bin/env bash
# Installs what afford needs from Debian 12's packages (only what is missing), then configures
# and builds it with 2 jobs. Sourced or run by run.sh and test.sh; safe to run again.
#
# Environment: AFFORD_BUILD_DIR (default: build), AFFORD_BUILD_TYPE (default: RelWithDebInfo),
#              AFFORD_JOBS (default: 2), AFFORD_SKIP_INSTALL=1 to skip the package step,
#              AFFORD_CMAKE_ARGS for more configure options and AFFORD_BUILD_TARGET for one target
#              (sanitize.sh builds its tree this way), AFFORD_BUILD_ESTIMATE for the first-build
#              time it announces.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AFFORD_BUILD_DIR:-$root/build}"
build_type="${AFFORD_BUILD_TYPE:-RelWithDebInfo}"
jobs="${AFFORD_JOBS:-2}"

packages=(
  build-essential cmake pkg-config ninja-build lld  # Ninja schedules the 2 jobs; lld links
  clang-format                                # the style every C++ file keeps (a test checks)
  libfastrtps-dev fastddsgen fastdds-tools   # DDS, IDL code generation, `fastdds` CLI
  libeigen3-dev libpcl-dev libopencv-dev      # geometry, clouds, images
  liboctomap-dev                              # occupancy (perception -> reach planner)
  libyaml-cpp-dev libfmt-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  libnanoflann-dev                            # kd-trees of hypothesis fusion
  liburdfdom-dev liborocos-kdl-dev libfcl-dev # robot model: URDF, kinematics, collision
  libompl-dev                                 # reach planner: sampling-based motion planning
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-rosidl python3-yaml                 # ROS 2's IDL parser, checks idl/; YAML of the rviz2 config check
  rosidl-core librosidl-runtime-c-cpp-dev     # rosidl_generate_interfaces builds afford_msgs (tests)
  cyclonedds-dev cyclonedds-tools             # the foreign-vendor ROS 2-style peer (tests), ddsperf
  iproute2 python3-matplotlib                 # simulated hosts (ip netns); latency.sh's plot
  openssl                                     # DDS Security keystores (security.sh)
  clang libclang-rt-dev                       # sanitizers and libFuzzer (sanitize.sh)
)

log() { printf '[setup] %s\n' "$*"; }

if [[ "${AFFORD_SKIP_INSTALL:-0}" != 1 ]]; then
  # One dpkg-query for every package (one per package took a second).
  declare -A installed=()
  while read -r name want ok state; do
    [[ "$want $ok $state" == "install ok installed" ]] && installed[$name]=1
  done < <(dpkg-query -W -f='${Package} ${Status}\n' "${packages[@]}" 2>/dev/null || true)
  missing=()
  for p in "${packages[@]}"; do
    [[ -n "${installed[$p]:-}" ]] || missing+=("$p")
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
# Ninja when there is no tree yet or the tree is Ninja's (an existing Makefiles tree keeps its
# generator: cmake refuses to switch one).
generator=()
if [[ ! -f "$build_dir/CMakeCache.txt" ]] || grep -q "^CMAKE_GENERATOR:INTERNAL=Ninja$" "$build_dir/CMakeCache.txt"; then
  command -v ninja >/dev/null && generator=(-G Ninja)
fi
# Configured once per set of options: after that the build itself re-runs cmake when a
# CMakeLists.txt or an IDL directory changed (a configure each call took 2 s).
configuration="$build_type|${AFFORD_CMAKE_ARGS:-}|${generator[*]}"
stamp="$build_dir/.afford_configured"
if [[ -f "$build_dir/CMakeCache.txt" && ( -f "$build_dir/build.ninja" || -f "$build_dir/Makefile" ) &&
      -f "$stamp" && "$(cat "$stamp")" == "$configuration" ]]; then
  log "configured $build_dir ($build_type${AFFORD_CMAKE_ARGS:+ ${AFFORD_CMAKE_ARGS}}) already"
else
  log "configuring $build_dir ($build_type${AFFORD_CMAKE_ARGS:+ ${AFFORD_CMAKE_ARGS}})"
  rm -f "$stamp"
  read -r -a cmake_args <<<"${AFFORD_CMAKE_ARGS:-}"
  cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="$build_type" "${cmake_args[@]}" \
    >"$build_dir/configure.log" 2>&1 || { cat "$build_dir/configure.log"; exit 1; }
  printf '%s' "$configuration" >"$stamp"
fi
targets=()
[[ -n "${AFFORD_BUILD_TARGET:-}" ]] && targets=(--target "$AFFORD_BUILD_TARGET")
if [[ -f "$build_dir/.afford_built" ]]; then
  log "building with $jobs jobs: what changed since the last build (log: $build_dir/build.log)"
else
  log "building with $jobs jobs (log: $build_dir/build.log); a first build takes ${AFFORD_BUILD_ESTIMATE:-about 8 minutes} on 2 cores"
fi
start=$(date +%s)
cmake --build "$build_dir" -j "$jobs" "${targets[@]}" >"$build_dir/build.log" 2>&1 &
build_pid=$!
# A background job of a script ignores Ctrl-C: stop the build (Ninja stops its compilers) with us.
trap 'pkill -TERM -P "$build_pid" 2>/dev/null || true; kill -TERM "$build_pid" 2>/dev/null || true
      log "build interrupted"; exit 130' INT TERM
# Progress every 15 s: the step count and the latest step, from the build's own lines
# ("[123/409] Building CXX object ..." from Ninja, "[ 45%] Building ..." from make).
last=""
while kill -0 "$build_pid" 2>/dev/null; do
  for _ in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15; do
    kill -0 "$build_pid" 2>/dev/null || break
    sleep 1
  done
  kill -0 "$build_pid" 2>/dev/null || break
  line=$(grep -E '^\[ *[0-9]+(/[0-9]+|%)\]' "$build_dir/build.log" | tail -1 || true)
  [[ -z "$line" || "$line" == "$last" ]] && continue
  last="$line"
  elapsed=$(( $(date +%s) - start ))
  if [[ "$line" =~ ^\[([0-9]+)/([0-9]+)\]\ (.*)$ ]]; then
    what="${BASH_REMATCH[3]}"
    log "$(printf '%3d%% (%s of %s steps, %d:%02d) %s' $(( BASH_REMATCH[1] * 100 / BASH_REMATCH[2] )) \
      "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}" $((elapsed / 60)) $((elapsed % 60)) "${what##*/}")"
  else
    log "$(printf '%d:%02d %s' $((elapsed / 60)) $((elapsed % 60)) "$line")"
  fi
done
if ! wait "$build_pid"; then
  trap - INT TERM
  grep -E "error|Error|FAILED" -A3 "$build_dir/build.log" | head -60
  log "build failed; the whole log is $build_dir/build.log"
  exit 1
fi
trap - INT TERM
touch "$build_dir/.afford_built"
log "built in $(( $(date +%s) - start )) s; executables in $build_dir/bin"
