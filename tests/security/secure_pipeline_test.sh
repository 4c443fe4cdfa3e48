#!/usr/bin/env bash
# ctest Security.PipelineRunsSecured: the whole pipeline with DDS Security on, and who sees it.
#   - afford_pipeline --transport secure: every node authenticates with its own enclave
#     (/afford/<component>) of the test keystore, on the wall scene with a lean task (Ln); it
#     must answer the task with a plan executed by the secured simulated controller (exit 0),
#     then plan the task again from the joint state the execution left.
#   - afford_monitor --transport secure (enclave /afford/monitor), another process, must receive
#     the clouds, primitives, affordances, hypotheses and status (decrypted, across processes).
#   - afford_monitor without security on the same domain must receive nothing at all.
# Usage: secure_pipeline_test.sh BIN_DIR KEYSTORE WORK_DIR   (ctest passes them)
set -euo pipefail
bin="$1"; keystore="$2"; work="$3"
domain="${AFFORD_SECURITY_DOMAIN:-191}"
mkdir -p "$work"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

# The suite's shared maps (AFFORD_TEST_MAPS, built once by the ctest fixture Pipeline.Maps); built
# here when absent or stale, e.g. when the script runs on its own.
maps="${AFFORD_TEST_MAPS:-$work/maps}"
"$(dirname "${BASH_SOURCE[0]}")/../support/test_maps.sh" "$bin" "$maps"

secure=(--transport secure --keystore "$keystore" --domain "$domain")
topics=(points primitives affordances hypotheses status)
# The secured monitor stops by itself once it has received every topic (--until), and gives up
# after --timeout; the open one listens until it is stopped below.
until_args=()
for t in "${topics[@]}"; do until_args+=(--until "$t=1"); done
monitor_deadline="${AFFORD_SECURITY_MONITOR_DEADLINE:-150}"
"$bin/afford_monitor" "${secure[@]}" "${until_args[@]}" --timeout "$monitor_deadline" --quiet \
  --json "$work/secure_monitor.json" >"$work/secure_monitor.log" 2>&1 &
secure_monitor=$!
pids+=($secure_monitor)
"$bin/afford_monitor" --transport shm_udp --domain "$domain" --duration 900 --quiet --json "$work/open_monitor.json" \
  >"$work/open_monitor.log" 2>&1 &
open_monitor=$!
pids+=($open_monitor)

# The pipeline answers the task in about 15 s on a quiet machine. The deadlines are for a loaded
# one, where the handshakes of nine secured participants and each planning attempt take several
# times as long: the answer (AFFORD_SECURITY_DEADLINE, 240 s), each node's handshakes with the
# nodes started before it (--handshake-wait, 30 s, after which the node is started again), the
# task's wait for a reachable hypothesis (180 s), a reach request's wait for its scene (40 s) and
# the planning budget (5 s, RRTConnect stops at its first path). With --stay the pipeline then
# keeps running until it is stopped, so that the secured monitor, whose own handshakes with the
# nine may end after the answer, still receives every topic. With --execute the answer includes the
# plan's execution on the simulated controller, and a second plan from where it left the robot.
deadline="${AFFORD_SECURITY_DEADLINE:-240}"
start=$(date +%s)
"$bin/afford_pipeline" "${secure[@]}" --log-level info --scene wall --task Ln --base-pose 0.45 0 0 0 0 0 1 \
  --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map" --stay --execute \
  --seconds $(( deadline + monitor_deadline * 2 + 60 )) --planning-time 5 --task-timeout 180 --scene-wait 40 \
  --handshake-wait 30 --out "$work" >"$work/pipeline.log" 2>&1 &
pipeline=$!
pids+=($pipeline)
show_log() {
  grep -E "warn|error|task|plan|===|found|hypotheses:|participant\(s\)|staying" "$work/pipeline.log" |
    grep -v "refused participant" | tail -40 || true
}
# Wait for the answer: the pipeline's "staying up" line, its exit, or the deadline.
while ! grep -q "staying up" "$work/pipeline.log" && kill -0 "$pipeline" 2>/dev/null &&
      (( $(date +%s) - start < deadline )); do
  sleep 1
done
if ! grep -q "staying up" "$work/pipeline.log"; then
  show_log
  if kill -0 "$pipeline" 2>/dev/null; then
    echo "[security] FAIL: no answer to the task Ln within $deadline s (waited for the secured nodes' handshakes, reachable hypotheses, then the plan; the last progress lines above say how far it got)"
  else
    status=0
    wait "$pipeline" || status=$?
    echo "[security] FAIL: the secured pipeline exited with $status before answering the task Ln (see the lines above)"
  fi
  exit 1
fi
echo "[security] the secured pipeline answered after $(( $(date +%s) - start )) s"
# Wait for the secured monitor to receive every topic (it exits 0), or to give up (exit 3).
monitor_status=0
wait "$secure_monitor" || monitor_status=$?
echo "[security] the secured monitor finished with status $monitor_status after $(( $(date +%s) - start )) s"
# Fast DDS 2.9.1 now and then leaves a pair of secured participants discovered but never
# authenticated, for good (the pipeline starts such a node again; see --handshake-wait): the
# monitor then misses that node's topics however long it waits. Once, a second secured monitor, a
# new participant with new handshakes, listens again while the pipeline stays up.
if [[ $monitor_status -ne 0 ]]; then
  tail -2 "$work/secure_monitor.log"
  mv "$work/secure_monitor.log" "$work/secure_monitor.first.log"
  echo "[security] the secured monitor missed a topic (a handshake that never completed?): a second secured monitor listens for up to $monitor_deadline s"
  "$bin/afford_monitor" "${secure[@]}" "${until_args[@]}" --timeout "$monitor_deadline" --quiet \
    --json "$work/secure_monitor.json" >"$work/secure_monitor.log" 2>&1 &
  secure_monitor=$!
  pids+=($secure_monitor)
  monitor_status=0
  wait "$secure_monitor" || monitor_status=$?
  echo "[security] the second secured monitor finished with status $monitor_status after $(( $(date +%s) - start )) s"
fi
# Both stop at SIGTERM: the pipeline's exit status is the task's, the monitor writes its summary.
kill -TERM "$pipeline" "$open_monitor" 2>/dev/null || true
status=0
wait "$pipeline" || status=$?
wait "$open_monitor" 2>/dev/null || true
pids=()
show_log
if [[ $status -ne 0 ]]; then
  echo "[security] FAIL: the secured pipeline exited with $status: the task Ln was answered without a plan, or the plan was not executed (see the lines above)"
  exit 1
fi
# --execute: the plan went through the secured FollowJointTrajectory action (services rq/ and rr/,
# granted by pattern), and the task asked again planned from the joint state it left.
grep -E "^execution:|joint state after it" "$work/pipeline.log" || true
if ! grep -qE "^next task: .* SUCCESS, .*executed: SUCCEEDED" "$work/pipeline.log"; then
  echo "[security] FAIL: the task asked again after the execution was not planned and executed (see the lines above)"
  exit 1
fi
if [[ $monitor_status -ne 0 ]]; then
  tail -5 "$work/secure_monitor.log"
  echo "[security] FAIL: the secured monitor did not receive every one of ${topics[*]} within $monitor_deadline s (exit $monitor_status; its summary follows)"
fi
/usr/bin/python3 - "$work/secure_monitor.json" "$work/open_monitor.json" <<'PY'
import json, sys
secure, open_ = (json.load(open(p)) for p in sys.argv[1:3])
topics = ["points", "primitives", "affordances", "hypotheses", "status"]
failures = []
for t in topics:
    if secure[t]["received"] == 0:
        failures.append(f"the secured monitor received no {t}")
    if open_[t]["received"] != 0:
        failures.append(f"the monitor without a certificate received {open_[t]['received']} {t}")
for t in ["imu", "patches", "occupancy", "reachable"]:
    if open_[t]["received"] != 0:
        failures.append(f"the monitor without a certificate received {open_[t]['received']} {t}")
print("[security] secured monitor:", {t: secure[t]["received"] for t in topics})
print("[security] monitor without a certificate:", {t: open_[t]["received"] for t in topics})
if failures:
    print("[security] FAIL: " + "; ".join(failures))
    sys.exit(1)
print("[security] PASS")
PY
