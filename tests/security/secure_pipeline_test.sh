#!/usr/bin/env bash
# ctest Security.PipelineRunsSecured: the whole pipeline with DDS Security on, and who sees it.
#   - afford_pipeline --transport secure: every node authenticates with its own enclave
#     (/afford/<component>) of the test keystore, on the wall scene with a lean task (Ln); it
#     must answer the task with a plan (exit 0).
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
# The monitors listen until the pipeline is done (they are stopped below), at most 600 s.
"$bin/afford_monitor" "${secure[@]}" --duration 600 --quiet --json "$work/secure_monitor.json" \
  >"$work/secure_monitor.log" 2>&1 &
pids+=($!)
"$bin/afford_monitor" --transport shm_udp --domain "$domain" --duration 600 --quiet --json "$work/open_monitor.json" \
  >"$work/open_monitor.log" 2>&1 &
pids+=($!)

# The pipeline returns as soon as the task is answered (about 15 s on a quiet machine). The
# deadlines are for a loaded one, where the handshakes of nine secured participants and each
# planning attempt take several times as long: the whole run (AFFORD_SECURITY_DEADLINE, 240 s),
# each node's handshakes with the nodes started before it (--handshake-wait, 30 s, after which
# the node is started again), the task's wait for a reachable hypothesis (180 s), a reach
# request's wait for its scene (40 s) and the planning budget (5 s, RRTConnect stops at its
# first path).
deadline="${AFFORD_SECURITY_DEADLINE:-240}"
status=0
start=$(date +%s)
"$bin/afford_pipeline" "${secure[@]}" --log-level info --scene wall --task Ln --base-pose 0.45 0 0 0 0 0 1 \
  --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map" --seconds "$deadline" \
  --planning-time 5 --task-timeout 180 --scene-wait 40 --handshake-wait 30 --out "$work" >"$work/pipeline.log" 2>&1 || status=$?
echo "[security] the secured pipeline finished in $(( $(date +%s) - start )) s with status $status"
grep -E "warn|error|task|plan|===|found|hypotheses:|participant\(s\)" "$work/pipeline.log" | grep -v "refused participant" | tail -40 || true
if [[ $status -ne 0 ]]; then
  echo "[security] FAIL: the secured pipeline exited with $status: no plan for the task Ln within $deadline s (waited for the secured nodes' handshakes, reachable hypotheses, then the plan; the last progress lines above say how far it got)"
  exit 1
fi
# Both monitors stop at SIGTERM and write their summaries (a script's background jobs ignore SIGINT).
kill -TERM "${pids[@]}" 2>/dev/null || true
wait "${pids[@]}" 2>/dev/null || true
pids=()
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
