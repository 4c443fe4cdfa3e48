#!/usr/bin/env bash
# The tests of the code that reads outside input (files, PointCloud2 and CDR, config, maps,
# snapshots, the nodes' inputs: the tests marked INPUT in tests/CMakeLists.txt) under
# AddressSanitizer and UndefinedBehaviorSanitizer, and the parsers' fuzzers: a second build tree
# (default build-sanitize) compiled by clang with AFFORD_SANITIZE, AFFORD_FUZZ and
# AFFORD_INPUT_TESTS_ONLY, which builds only those tests, the fuzzers and what they link (target
# afford_tests), at -O1 with line tables, and compiles the IDL code the main tree generated (no
# second fastddsgen run). Then ctest there, then each fuzz target for AFFORD_FUZZ_SECONDS
# (default 30; two at a time) from the generated seed corpus. Any sanitizer report fails its test.
# The whole-pipeline scripts (interop, reliability, security), the planning scenarios and the
# executables' two-process tests run in the normal build only: they keep wall-clock budgets that a
# sanitized build, 6-60 times slower, does not, and the input handling they go through is tested
# here in the libraries. Long computations on a test's own inputs (stability maps built from the
# robot model, topic-model training) skip themselves here (AFFORD_SKIP_UNDER_SANITIZERS).
# test.sh runs this after the normal suite when CI=true or AFFORD_SANITIZE=1.
#
# Environment: AFFORD_SANITIZE_BUILD_DIR (default: build-sanitize), AFFORD_FUZZ_SECONDS (30),
#              AFFORD_JOBS (2), AFFORD_SKIP_INSTALL=1 to skip the package step, AFFORD_BUILD_DIR
#              (the main tree whose generated IDL code is reused when it is there; default build).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AFFORD_SANITIZE_BUILD_DIR:-$root/build-sanitize}"
main_build="${AFFORD_BUILD_DIR:-$root/build}"
jobs="${AFFORD_JOBS:-2}"
fuzz_seconds="${AFFORD_FUZZ_SECONDS:-30}"
log() { printf '[sanitize] %s\n' "$*"; }
[[ "$fuzz_seconds" =~ ^[0-9]+$ ]] || { log "AFFORD_FUZZ_SECONDS='$fuzz_seconds' is not a number of seconds"; exit 2; }

# The generated IDL code of the main tree, when it has all of it (else this tree generates its own).
pregenerated=""
if [[ -f "$main_build/generated/idl/afford_msgs/msg/TaskRequestPubSubTypes.cxx" ]]; then
  pregenerated="-DAFFORD_IDL_PREGENERATED=$main_build/generated/idl"
fi
# The Debian packages (clang and its runtimes among them), then this tree, as setup.sh builds.
AFFORD_BUILD_DIR="$build_dir" AFFORD_BUILD_TYPE=RelWithDebInfo AFFORD_BUILD_TARGET=afford_tests \
  AFFORD_BUILD_ESTIMATE="${AFFORD_SANITIZE_ESTIMATE:-about 8 minutes}" \
  AFFORD_CMAKE_ARGS="-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DAFFORD_SANITIZE=ON -DAFFORD_FUZZ=ON \
-DAFFORD_INPUT_TESTS_ONLY=ON -DAFFORD_BUILD_BENCHMARKS=OFF -DAFFORD_FUZZ_SECONDS=$fuzz_seconds $pregenerated" \
  "$root/launch_scripts/setup.sh"

# halt_on_error: the first report ends the process, so the test fails; LeakSanitizer's reports of
# what third-party libraries keep until exit are suppressed by name (tests/sanitizers/lsan.supp).
# new_delete_type_mismatch=0: Debian's libfastrtps 2.9 itself deletes its StatisticsReaderImpl with the
# wrong size when a reader is destroyed (reported inside the library, at every participant's end).
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:new_delete_type_mismatch=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
start=$(date +%s)
set +e
ctest --test-dir "$build_dir" -j "$jobs" --output-on-failure --timeout 900 -LE fuzz "$@"
suite=$?
# Two fuzzers at a time (each is one process on one core), each for its full AFFORD_FUZZ_SECONDS.
ctest --test-dir "$build_dir" -j "$jobs" --output-on-failure -L fuzz
fuzz=$?
set -e
log "sanitized suite: status $suite; fuzzing ($fuzz_seconds s per target): status $fuzz; $(( $(date +%s) - start )) s"
(( suite == 0 && fuzz == 0 ))
