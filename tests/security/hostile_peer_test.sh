#!/usr/bin/env bash
# ctest Security.HostilePeerIsRefusedAndSurvived: the split pipeline (one process per component,
# as launch_scripts/run_processes.sh runs it, on the default shared-memory + UDP transport) on the
# wall scene, and an unauthenticated peer on its domain (afford_hostile_peer) replaying an audit's
# findings: a reach request for RRTstar with 120 s and one for a planner that is none, clouds of
# 20 003 and 200 003 one-byte fields, a stranger's camera pose, an 8 MB frame_id, a 1 MB label, a
# label forging a log line with ANSI escapes, an unknown label, an outsized cloud. The peer checks
# each answer, every component's status and memory; then this script checks that
#   - every component is still running,
#   - a valid task (a lean) is still planned: within the robot's reach, so on the camera's own pose
#     (the stranger's would put the wall 50 m away),
#   - no log line is longer than 4 kB and none starts with the line the label tried to forge.
# Usage: hostile_peer_test.sh BIN_DIR TEST_BIN_DIR WORK_DIR
# Environment: AFFORD_HOSTILE_DOMAIN (208), AFFORD_HOSTILE_DEADLINE (120 s per awaited event).
set -euo pipefail
bin="$1"; tests="$2"; work="$3"
domain="${AFFORD_HOSTILE_DOMAIN:-208}"
deadline="${AFFORD_HOSTILE_DEADLINE:-120}"
rm -rf "$work"; mkdir -p "$work/logs"
base_pose=(0.45 0 0 0 0 0 1)
common=(--domain "$domain" --transport shm_udp --log-level info)
forged="[00:00:00.000] [execution_planning] [info] FORGED by a task label"

declare -A pid
cleanup() {
  for c in "${!pid[@]}"; do kill "${pid[$c]}" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
fail() { echo "[hostile] FAIL: $*"; for c in "${!pid[@]}"; do echo "--- $c"; tail -5 "$work/logs/$c.log" | cut -c1-300; done; exit 1; }

maps="${AFFORD_TEST_MAPS:-$work/maps}"
"$(dirname "${BASH_SOURCE[0]}")/../support/test_maps.sh" "$bin" "$maps"

declare -A args
args[scene_source]="--scene wall --rate 5"
args[perception]=""
args[affordance_hierarchy]=""
args[hypothesis_fusion]=""
args[reachability]="--base-pose ${base_pose[*]} --left-hand-map $maps/left_hand.map --right-hand-map $maps/right_hand.map"
args[reach_planner]="--base-pose ${base_pose[*]}"
args[execution_planning]="--base-pose ${base_pose[*]} --task-timeout 60"
for c in scene_source perception affordance_hierarchy hypothesis_fusion reachability reach_planner execution_planning; do
  # shellcheck disable=SC2086
  "$bin/afford_$c" "${common[@]}" ${args[$c]} >"$work/logs/$c.log" 2>&1 &
  pid[$c]=$!
done
echo "[hostile] split pipeline started on domain $domain; waiting for reachable hypotheses"
"$bin/afford_monitor" "${common[@]}" --until reachable=1 --timeout "$deadline" --quiet >"$work/logs/monitor.log" 2>&1 ||
  fail "no reachable hypotheses within $deadline s of the start"

"$tests/afford_hostile_peer" --domain "$domain" --transport shm_udp --deadline "$deadline" --forged "$forged" \
  2>&1 | tee "$work/logs/hostile_peer.log"
[[ ${PIPESTATUS[0]} == 0 ]] || fail "the hostile peer's checks failed (see above)"

for c in "${!pid[@]}"; do
  kill -0 "${pid[$c]}" 2>/dev/null || fail "$c (pid ${pid[$c]}) is gone"
done
echo "[hostile] every component still running"

"$bin/afford_pipeline" --observe "${common[@]}" --task Ln --task-id hostile-after --base-pose "${base_pose[@]}" \
  --task-delay 0 --seconds 120 --out "$work" >"$work/logs/task.log" 2>&1 ||
  fail "no plan for a valid lean after the hostile peer (see $work/logs/task.log)"
echo "[hostile] a valid task is still planned: $(grep '^plan:' "$work/logs/task.log")"
longest=0; longest_in=""
for f in "$work"/logs/*.log; do
  n=$(awk '{ if (length($0) > m) m = length($0) } END { print m + 0 }' "$f")
  if (( n > longest )); then longest=$n; longest_in=$f; fi
done
echo "[hostile] longest log line: $longest bytes ($longest_in)"
(( longest <= 4096 )) || fail "a log line of $longest bytes in $longest_in: input reached the log unbounded"
# A forged line starts with the forged text; the label's escaped echo (\n...) stays inside its line.
component_logs=()
for c in "${!pid[@]}"; do component_logs+=("$work/logs/$c.log"); done
if awk -v f="$forged" 'index($0, f) == 1 { found = 1 } END { exit !found }' "${component_logs[@]}"; then
  fail "a log line forged by a task label starts with: $forged"
fi
echo "[hostile] no forged log line"
echo "[hostile] PASS"
