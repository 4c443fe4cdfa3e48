#!/usr/bin/env bash
# Installs, builds, then runs the whole test suite with ctest (2 jobs); with CI=true or
# AFFORD_SANITIZE=1 also the sanitized suite and the fuzzers (sanitize.sh). The exit status is the
# suite's. Extra arguments go to ctest, e.g. `./launch_scripts/test.sh -L foundation`.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/setup.sh"
build_dir="${AFFORD_BUILD_DIR:-$root/build}"
# Stale shared-memory segments of killed runs confuse Fast DDS's SHM transport.
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
echo "[test] ctest in $build_dir"
start=$(date +%s)
set +e
ctest --test-dir "$build_dir" -j "${AFFORD_JOBS:-2}" --output-on-failure --timeout 300 "$@"
status=$?
set -e
echo "[test] suite finished in $(( $(date +%s) - start )) s with status $status"
# In CI (or with AFFORD_SANITIZE=1): the suite again under ASan and UBSan, and the fuzzers.
if [[ "${CI:-}" == true || "${AFFORD_SANITIZE:-0}" == 1 ]]; then
  set +e
  "$root/launch_scripts/sanitize.sh"
  sanitized=$?
  set -e
  echo "[test] sanitizers and fuzzing finished with status $sanitized"
  (( status == 0 )) && status=$sanitized
fi
exit $status
