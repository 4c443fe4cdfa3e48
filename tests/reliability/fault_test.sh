#!/usr/bin/env bash
# ctest Reliability.KillAndRestart: faults injected into the split pipeline (one process per
# component, as launch_scripts/run_processes.sh runs it) on the wall scene, by SIGKILL, each
# followed by a restart with the same arguments. What must hold:
#   1. State topics are re-delivered to a restarted node (transient local). The camera is paused
#      (SIGSTOP) so nothing new is published; then the hierarchy, fusion and reachability are each
#      killed and restarted in turn, and each must publish its output again: it can only do that
#      from the inputs re-delivered to it (fusion also from its snapshot, restored with the same
#      hypothesis ids).
#   2. With the camera still paused, the reach planner is killed and restarted, and a task sent:
#      it is planned on the re-delivered primitives, occupancy and reachable hypotheses.
#   3. A reliable command is not lost across a restart: the reach planner is killed, a task is
#      sent (execution planning accepts it and sends its request to no one), and the planner
#      restarted; execution planning's answer deadline re-sends the request, and the task is
#      planned.
#   4. The pipeline recovers mid-stream: with the camera running, the camera and then perception
#      are killed and restarted; new clouds, primitives and reachable hypotheses arrive.
# Prints every fault and what recovered. Usage: fault_test.sh BIN_DIR WORK_DIR
# Environment: AFFORD_FAULT_TRANSPORT (loopback; see below), AFFORD_FAULT_DOMAIN (201).
set -euo pipefail
bin="$1"; work="$2"
domain="${AFFORD_FAULT_DOMAIN:-201}"
rm -rf "$work/logs"; mkdir -p "$work/logs"
base_pose=(0.45 0 0 0 0 0 1)
# UDP on 127.0.0.1: with Fast DDS 2.9's shared-memory transport (AFFORD_FAULT_TRANSPORT=shm_udp),
# perception stopped receiving a restarted camera's clouds after the kills of step 1-3 (step 4
# fails; a single camera kill recovers): a SIGKILLed process can leave a peer's shared-memory port
# unusable, which `fastdds shm clean` before the restart does not repair. A known Fast DDS fault
# (eProsima/Fast-DDS issues #2811, #5053, #5469; pull request #4728), not fixed in Debian's 2.9.1.
transport="${AFFORD_FAULT_TRANSPORT:-loopback}"
common=(--domain "$domain" --transport "$transport" --log-level info)

declare -A pid args
cleanup() {
  for c in "${!pid[@]}"; do kill -CONT "${pid[$c]}" 2>/dev/null || true; kill "${pid[$c]}" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
fail() { echo "[fault] FAIL: $*"; for c in "${!pid[@]}"; do echo "--- $c"; tail -5 "$work/logs/$c.log"; done; exit 1; }

# The suite's shared maps (AFFORD_TEST_MAPS, built once by the ctest fixture Pipeline.Maps); built
# here when absent or stale, e.g. when the script runs on its own.
maps="${AFFORD_TEST_MAPS:-$work/maps}"
"$(dirname "${BASH_SOURCE[0]}")/../support/test_maps.sh" "$bin" "$maps"

args[scene_source]="--scene wall --rate 5"
args[perception]=""
args[affordance_hierarchy]=""
args[hypothesis_fusion]="--snapshot $work/fusion.snapshot --snapshot-period 1"
args[reachability]="--base-pose ${base_pose[*]} --left-hand-map $maps/left_hand.map --right-hand-map $maps/right_hand.map"
args[reach_planner]="--base-pose ${base_pose[*]}"
args[execution_planning]="--base-pose ${base_pose[*]} --task-timeout 60"
rm -f "$work/fusion.snapshot"

start() {
  # shellcheck disable=SC2086
  "$bin/afford_$1" "${common[@]}" ${args[$1]} >>"$work/logs/$1.log" 2>&1 &
  pid[$1]=$!
}
# restart NAME: SIGKILL, then the same command again.
restart() {
  kill -KILL "${pid[$1]}"
  wait "${pid[$1]}" 2>/dev/null || true
  echo "[fault] SIGKILL $1 (pid ${pid[$1]}) at $(date +%T.%N | cut -c1-12)"
  echo "=== SIGKILL, restarted ===" >>"$work/logs/$1.log"
  # What a supervisor does before restarting: remove the dead process's shared-memory segments.
  clean_shm
  start "$1"
}
clean_shm() { [[ "$transport" != shm_udp ]] || fastdds shm clean >/dev/null 2>&1 || true; }
# observe NAME TOPIC=N...: an afford_monitor on the domain until each TOPIC received N messages
# (exit 0) or the deadline passed (exit 3); its summary in NAME.json. The deadline is generous
# (AFFORD_FAULT_DEADLINE, 120 s): on a loaded machine a restarted node's discovery and first output
# take several times what they take on a quiet one, and a passing step returns at the event.
deadline="${AFFORD_FAULT_DEADLINE:-120}"
observe() {
  local name="$1"; shift
  local until=()
  for u in "$@"; do until+=(--until "$u"); done
  "$bin/afford_monitor" --domain "$domain" --transport "$transport" "${until[@]}" --timeout "$deadline" --quiet \
    --json "$work/$name.json" >"$work/logs/monitor_$name.log" 2>&1
}
# count NAME FIELD: how many FIELD messages the monitor of NAME received.
count() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]]['received'])" "$work/$1.json" "$2"; }
# task NAME: afford_pipeline --observe sends a lean and waits for its plan (exit 0 = planned).
task() {
  "$bin/afford_pipeline" --observe "${common[@]}" --task Ln --task-id "fault-$1" --base-pose "${base_pose[@]}" --task-delay 0 \
    --seconds "${2:-90}" --out "$work" >"$work/logs/task_$1.log" 2>&1
}

for c in scene_source perception affordance_hierarchy hypothesis_fusion reachability reach_planner execution_planning; do
  start "$c"
done
echo "[fault] split pipeline started on domain $domain; waiting for reachable hypotheses"
observe warmup reachable=2 || fail "no 2 reachable hypothesis arrays within $deadline s of the start"
faults=0

# 1. Re-delivery of state to restarted nodes, with the camera paused.
kill -STOP "${pid[scene_source]}"
echo "[fault] camera paused (SIGSTOP); letting the pipeline drain"
sleep 8
for pair in affordance_hierarchy:affordances hypothesis_fusion:hypotheses reachability:reachable; do
  c="${pair%%:*}"; topic="${pair##*:}"
  restart "$c"; faults=$((faults + 1))
  t0=$(date +%s)
  observe "redelivery_$c" "$topic=1" ||
    fail "restarted $c published no $topic within $deadline s with the camera paused: its inputs were not re-delivered"
  echo "[fault] $c restarted: published $(count "redelivery_$c" "$topic") $topic array(s) from re-delivered state, $(( $(date +%s) - t0 )) s after the restart"
done
grep -q "restored" "$work/logs/hypothesis_fusion.log" || fail "the restarted fusion did not restore its snapshot"
grep "restored" "$work/logs/hypothesis_fusion.log" | tail -1 | sed 's/^/[fault]   /'

# 2. A task planned after a reach planner restart, on re-delivered state only.
restart reach_planner; faults=$((faults + 1))
sleep 3
task paused 60 || fail "no plan with the camera paused after a reach planner restart (see $work/logs/task_paused.log)"
echo "[fault] reach_planner restarted: $(grep '^plan:' "$work/logs/task_paused.log")"

# 3. A task whose request went to a killed planner is still planned.
kill -KILL "${pid[reach_planner]}"; wait "${pid[reach_planner]}" 2>/dev/null || true
echo "[fault] SIGKILL reach_planner; sending a task while it is down"; faults=$((faults + 1))
echo "=== SIGKILL, restarted ===" >>"$work/logs/reach_planner.log"
task down 120 &
task_pid=$!
sent=0
for _ in $(seq 1 $(( deadline * 5 ))); do
  if grep -q "request 'fault-down#1'" "$work/logs/execution_planning.log"; then sent=1; break; fi
  sleep 0.2
done
[[ $sent == 1 ]] || fail "execution planning sent no request for task fault-down within $deadline s"
sleep 2
clean_shm
start reach_planner
echo "[fault] reach_planner restarted after the request was sent"
wait "$task_pid" || fail "the task sent while the planner was down was lost (see $work/logs/task_down.log)"
echo "[fault] task answered: $(grep '^plan:' "$work/logs/task_down.log")"
grep "fault-down" "$work/logs/execution_planning.log" | tail -4 | sed 's/^/[fault]   /'

# 4. Mid-stream: camera and perception killed with the camera running.
kill -CONT "${pid[scene_source]}"
echo "[fault] camera resumed"
for c in scene_source perception; do
  restart "$c"; faults=$((faults + 1))
  t0=$(date +%s)
  observe "recovery_$c" points=2 primitives=2 reachable=2 ||
    fail "after restarting $c: only $(count "recovery_$c" points) clouds, $(count "recovery_$c" primitives) primitive arrays and $(count "recovery_$c" reachable) reachable arrays of 2 each within $deadline s"
  echo "[fault] $c restarted mid-stream: $(count "recovery_$c" points) clouds, $(count "recovery_$c" primitives) primitive arrays, $(count "recovery_$c" reachable) reachable arrays within $(( $(date +%s) - t0 )) s"
done
echo "[fault] PASS: $faults faults injected, the pipeline recovered from each"
