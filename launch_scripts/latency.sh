#!/usr/bin/env bash
# The latency harness: every case of build/bin/bench_latency plus Cyclone's ddsperf as a baseline,
# into one CSV and one PNG.
#   1. PointCloud2 ping-pong, 1 KiB .. 8 MiB, through our runtime ("afford") and through plain
#      Fast DDS ("raw"), intra-process, over shared memory (also with SCHED_FIFO and mlockall) and
#      over UDP loopback (one-way latency, one clock), and across two network namespaces joined by
#      a veth pair (half the round trip);
#   2. ddsperf ping/pong with the same payloads on the loopback and across the namespaces (its
#      round trip, halved);
#   3. the whole pipeline at 30 Hz with full 640x480 clouds (afford_pipeline --serve) observed by
#      bench_latency pipeline: camera stamp -> each stage -> reach plan.
# Results: build/latency/latency.csv and build/latency/latency.png.
#
# Environment: AFFORD_LATENCY_CASES (default "pingpong ddsperf netns pipeline"), AFFORD_LATENCY_SAMPLES (round trips per size, default 200), AFFORD_LATENCY_SIZES
# (default "1KiB 16KiB 64KiB 256KiB 1MiB 5MB 8MiB"), AFFORD_PIPELINE_SECONDS (default 60; 0 skips
# the pipeline), AFFORD_SKIP_NETNS=1 (no namespaces; they need root), plus those of setup.sh.
# Bounded: each size stops after 10 s, each ddsperf run after 6 s, the namespaces are removed on
# exit however it exits.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ "${AFFORD_SKIP_SETUP:-0}" == 1 ]] || "$root/launch_scripts/setup.sh"
build="${AFFORD_BUILD_DIR:-$root/build}"
bin="$build/bin"
out="$build/latency"
mkdir -p "$out"
csv="$out/latency.csv"
rm -f "$csv"
export AFFORD_QOS_FILE="${AFFORD_QOS_FILE:-$root/qos/afford_qos.xml}"
command -v fastdds >/dev/null && fastdds shm clean >/dev/null 2>&1 || true
read -r -a sizes <<<"${AFFORD_LATENCY_SIZES:-1KiB 16KiB 64KiB 256KiB 1MiB 5MB 8MiB}"
samples="${AFFORD_LATENCY_SAMPLES:-200}"
log() { printf '[latency] %s\n' "$*"; }
cases=" ${AFFORD_LATENCY_CASES:-pingpong ddsperf netns pipeline} "
want() { [[ "$cases" == *" $1 "* ]]; }
# Payload sizes in bytes (ddsperf reads "5MB" as 5 MiB; ours is 5,000,000 bytes).
bytes_of() {
  local v="${1%%[A-Za-z]*}" unit="${1##*[0-9.]}"
  case "$unit" in
    ""|B) echo "$v" ;; KiB) echo $((v * 1024)) ;; MiB) echo $((v * 1048576)) ;; kB) echo $((v * 1000)) ;;
    MB) echo $((v * 1000000)) ;; *) echo "[latency] size '$1': expected e.g. 1KiB, 5MB, 8MiB" >&2; return 2 ;;
  esac
}
# 1. Ping-pong on this host.
want pingpong && for transport in intra shm udp; do
  for impl in raw afford; do
    log "ping-pong: $impl over $transport"
    "$bin/bench_latency" pingpong --impl "$impl" --transport "$transport" --sizes "${sizes[@]}" --samples "$samples" \
      --domain 91 --csv "$csv"
  done
done

# The same over shared memory with the real-time process settings (SCHED_FIFO 80, locked memory):
# rows "shm_rt". Without the permission bench_latency warns and the rows are plain shm figures.
want pingpong && for impl in raw afford; do
  log "ping-pong: $impl over shm, SCHED_FIFO 80 and mlockall"
  "$bin/bench_latency" pingpong --impl "$impl" --transport shm --rt-priority 80 --mlockall --sizes "${sizes[@]}" \
    --samples "$samples" --domain 91 --csv "$csv"
done

# ddsperf's payload: its KS topic carries a sequence of octets of the given size.
cyclone_config() {  # cyclone_config INTERFACE|"" PEER...: unicast discovery of the peers
  local interface="" peers="" p
  [[ -n "$1" ]] && interface="<Interfaces><NetworkInterface name=\"$1\"/></Interfaces>"
  shift
  for p in "$@"; do peers+="<Peer address=\"$p\"/>"; done
  echo "<CycloneDDS><Domain Id=\"any\"><General>$interface<AllowMulticast>false</AllowMulticast>\
<MaxMessageSize>65000B</MaxMessageSize></General><Discovery><ParticipantIndex>auto</ParticipantIndex>\
<Peers>$peers</Peers></Discovery></Domain></CycloneDDS>"
}
# ddsperf_case LABEL PING_PREFIX PONG_PREFIX: one ping/pong run per size; the per-second lines of
# the ping side (round trip: mean, 50%, 90%, 99%, max, count) become CSV rows, halved.
ddsperf_case() {
  local label="$1" ping_prefix="$2" pong_prefix="$3" size
  for size in "${sizes[@]}"; do
    # shellcheck disable=SC2086
    $pong_prefix ddsperf -i 92 -D 8 pong >/dev/null 2>&1 &
    local pong=$!
    sleep 1
    # shellcheck disable=SC2086
    $ping_prefix ddsperf -i 92 -D 6 ping size "$(bytes_of "$size")" 2>/dev/null >"$out/ddsperf_${label}_$size.txt" || true
    wait "$pong" 2>/dev/null || true
    /usr/bin/python3 - "$out/ddsperf_${label}_$size.txt" "$label" "$size" "$csv" <<'PY'
import re, sys
path, label, size, csv = sys.argv[1:]
rows = [m.groupdict() for m in re.finditer(
    r"size (?P<size>\d+) mean \S+ min \S+ 50% (?P<p50>[\d.]+)us 90% (?P<p90>[\d.]+)us 99% (?P<p99>[\d.]+)us "
    r"max (?P<max>[\d.]+)us cnt (?P<cnt>\d+)", open(path).read())][1:]  # the first second warms up
if not rows:
    print(f"[latency] ddsperf {label} {size}: no round trips (see {path})"); sys.exit(0)
n = sum(int(r["cnt"]) for r in rows)
# Count-weighted mean of the per-second percentiles (ddsperf prints no whole-run percentiles); max of maxima.
w = lambda k: sum(float(r[k]) * int(r["cnt"]) for r in rows) / n / 2
mx = max(float(r["max"]) for r in rows) / 2
print(f"[latency] ddsperf {label:7s} {rows[0]['size']:>9s} B {n:6d} n rtt_half p50 {w('p50'):9.1f} p90 {w('p90'):9.1f} p99 {w('p99'):9.1f} max {mx:9.1f} us")
with open(csv, "a") as f:
    f.write(f"ddsperf,cyclone,{label},reliable,rtt_half,{rows[0]['size']},{n},0,rtt_half,{w('p50')},{w('p90')},{w('p99')},{mx}\n")
PY
  done
}
if want ddsperf; then
  log "ddsperf (Cyclone DDS) ping-pong on the loopback"
  export CYCLONEDDS_URI="$(cyclone_config lo 127.0.0.1)"
  ddsperf_case udp "" ""
fi

# 2. Across two simulated hosts.
if want netns && [[ "${AFFORD_SKIP_NETNS:-0}" != 1 && $(id -u) -eq 0 ]]; then
  # shellcheck source=netns.sh
  source "$root/launch_scripts/netns.sh"
  a="afford-$$-ping"; b="afford-$$-pong"
  trap 'netns_down "$a" "$b"' EXIT
  netns_up "$a" "$b"
  for impl in raw afford; do
    log "ping-pong: $impl across network namespaces (veth)"
    ip netns exec "$b" env AFFORD_PEERS=10.231.0.1 "$bin/bench_latency" pingpong --role pong --impl "$impl" \
      --transport peers --domain 93 &
    pong=$!
    ip netns exec "$a" env AFFORD_PEERS=10.231.0.2 "$bin/bench_latency" pingpong --role ping --impl "$impl" \
      --transport peers --domain 93 --sizes "${sizes[@]}" --samples "$samples" --csv "$csv" || true
    ip netns exec "$b" kill "$pong" 2>/dev/null || kill "$pong" 2>/dev/null || true
    wait "$pong" 2>/dev/null || true
  done
  want ddsperf && log "ddsperf across network namespaces"
  # Inside a namespace Cyclone picks the veth (the only interface besides lo); both sides list both.
  if want ddsperf; then
    export CYCLONEDDS_URI="$(cyclone_config "" 10.231.0.1 10.231.0.2)"
    ddsperf_case netns "ip netns exec $a" "ip netns exec $b" || true
  fi
  netns_down "$a" "$b"
  trap - EXIT
else
  log "skipping the network-namespace cases (need root; AFFORD_SKIP_NETNS=${AFFORD_SKIP_NETNS:-0})"
fi

# 3. The whole pipeline at 30 Hz, full 640x480 clouds, in one process (intra-process delivery).
pipeline_seconds="${AFFORD_PIPELINE_SECONDS:-60}"
if want pipeline && [[ "$pipeline_seconds" != 0 ]]; then
  maps="$build/maps"
  for hand in left_hand right_hand; do
    "$bin/afford_reachability" build-map --end-effector "$hand" --samples "${AFFORD_MAP_SAMPLES:-1000000}" \
      --out "$maps/$hand.map" --replace-stale --log-level warn >/dev/null
  done
  log "pipeline: afford_pipeline --serve on the valve scene at 30 Hz for $pipeline_seconds s, observed"
  "$bin/afford_pipeline" --serve --domain 94 --scene valve --rate 30 --base-pose 0.62 0 0 0 0 0 1 \
    --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map" --seconds $((pipeline_seconds + 15)) \
    >"$out/pipeline.log" 2>&1 &
  pipeline=$!
  "$bin/bench_latency" pipeline --domain 94 --seconds "$pipeline_seconds" --task Bi-Tn --task-period 5 --csv "$csv" \
    --log-level warn || true
  kill "$pipeline" 2>/dev/null || true
  wait "$pipeline" 2>/dev/null || true
fi

/usr/bin/python3 "$root/launch_scripts/plot_latency.py" "$csv" "$out/latency.png"
log "figures: $csv and $out/latency.png"
