#!/usr/bin/env bash
# ctest Reliability.Soak30Hz: the split pipeline (one process per component) under a 30 Hz camera
# with full 640x480 clouds of the valve scene, for AFFORD_SOAK_SECONDS (default 90 s, what the
# suite runs: 20 s of warm-up, then thirds of 30 s; a long soak is the same command with more
# seconds, e.g. AFFORD_SOAK_SECONDS=600). bench_latency's pipeline
# observer measures camera -> stage latencies and sends a Bi-Tn task every 5 s; every process's
# resident memory (VmRSS) is sampled every 2 s into memory.csv. Reports dropped frames, latency
# percentiles and memory over time, with the number of hypotheses the fusion tracks (its state,
# from ComponentStatus) beside it, and fails when
#   - a component's memory grows: the floor (lowest RSS) of the last third of the run exceeds the
#     floor of the middle third by more than 10 % + 16 MB. The first third is warm-up: stability
#     maps, history pools and the fusion's hypothesis set grow to their steady size there. The
#     floor, not the median, because a leak can never give memory back, so it raises the floor
#     at its own rate, while a large frame's working set comes and goes (the hierarchy sat 54 MB
#     higher for 45 s on one CI run, then dropped back below its middle-third level); an
#     unbounded leak of even 100 kB/s exceeds the margin's 16 MB over the 50 s between thirds,
#   - the camera was held back by its slow consumers: it must publish at least 1.5 times as many
#     frames as perception perceives. A producer blocked by its consumer publishes at the
#     consumer's pace (at most perceived + its history depth of 1); perception takes ~0.3 s a
#     frame on 2 CPUs, the camera ~33 ms, so a free camera publishes several times more even
#     when the 2 CPUs starve it below 30 Hz (17 Hz with a ratio of 2.9 on CI),
#   - a task sent more than 40 s before the end is unanswered (a lost command: execution
#     planning answers every task within its 20 s timeout + one planning budget),
#   - a command was lost (samples_lost of a reliable keep-all command topic in ComponentStatus).
# Usage: soak_test.sh BIN_DIR WORK_DIR
set -euo pipefail
bin="$1"; work="$2"
seconds="${AFFORD_SOAK_SECONDS:-90}"
domain="${AFFORD_SOAK_DOMAIN:-202}"
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -ge 60 ]] || { echo "AFFORD_SOAK_SECONDS='$seconds': at least 60"; exit 2; }
rm -rf "$work/logs" "$work/latency.csv"; mkdir -p "$work/logs"  # this run's figures only
base_pose=(0.43 0 0 0 0 0 1)
common=(--domain "$domain" --log-level info)
declare -A pid
cleanup() { for c in "${!pid[@]}"; do kill "${pid[$c]}" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

# The suite's shared maps (AFFORD_TEST_MAPS, built once by the ctest fixture Pipeline.Maps); built
# here when absent or stale, e.g. when the script runs on its own.
maps="${AFFORD_TEST_MAPS:-$work/maps}"
"$(dirname "${BASH_SOURCE[0]}")/../support/test_maps.sh" "$bin" "$maps"
map_args=(--left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map")
start() {
  local name="$1"; shift
  "$bin/afford_$name" "${common[@]}" "$@" >"$work/logs/$name.log" 2>&1 &
  pid[$name]=$!
}
start scene_source --scene valve --rate 30
start perception
start affordance_hierarchy --action-radius 2.5 --base-pose "${base_pose[@]}"
start hypothesis_fusion
start reachability --base-pose "${base_pose[@]}" "${map_args[@]}"
start reach_planner --base-pose "${base_pose[@]}"
start execution_planning --base-pose "${base_pose[@]}" --task-timeout 20
echo "[soak] split pipeline on domain $domain: valve at 30 Hz (640x480) for $seconds s"

# Memory: every process's VmRSS every 2 s.
echo "t_s,component,rss_kb" >"$work/memory.csv"
(
  t0=$(date +%s)
  while true; do
    t=$(( $(date +%s) - t0 ))
    for c in "${!pid[@]}"; do
      rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/${pid[$c]}/status" 2>/dev/null || true)
      [[ -n "$rss" ]] && echo "$t,$c,$rss" >>"$work/memory.csv"
    done
    sleep 2
  done
) &
sampler=$!

status=0
"$bin/bench_latency" pipeline "${common[@]}" --seconds "$seconds" --warmup 20 --task Bi-Tn --task-period 5 \
  --label soak --csv "$work/latency.csv" | tee "$work/logs/bench.log" || status=$?
kill "$sampler" 2>/dev/null || true
wait "$sampler" 2>/dev/null || true
[[ $status -eq 0 ]] || { echo "[soak] FAIL: bench_latency exited with $status"; exit 1; }
for c in "${!pid[@]}"; do
  kill -0 "${pid[$c]}" 2>/dev/null || { echo "[soak] FAIL: $c died during the soak"; tail -20 "$work/logs/$c.log"; exit 1; }
done

/usr/bin/python3 - "$work" "$seconds" <<'PY'
import csv, re, sys
work, seconds = sys.argv[1], int(sys.argv[2])
failures = []

# Memory over time, per component.
rows = list(csv.DictReader(open(f"{work}/memory.csv")))
by = {}
for r in rows:
    by.setdefault(r["component"], []).append((int(r["t_s"]), int(r["rss_kb"])))
times = range(0, seconds + 1, max(5, round(seconds / 50) * 5))  # the report's columns, about 10
print("[soak] memory (VmRSS, MB) at  " + "  ".join(f"{t:>4}s" for t in times))
for c, samples in sorted(by.items()):
    samples.sort()
    end = samples[-1][0]
    middle = [kb for t, kb in samples if end / 3 <= t < 2 * end / 3]
    last = [kb for t, kb in samples if t >= 2 * end / 3]
    line = "  ".join(f"{next((kb for t, kb in samples if t >= s), samples[-1][1]) / 1024:5.0f}" for s in times)
    if not middle or not last:
        failures.append(f"{c}: too few memory samples")
        continue
    m, l = min(middle), min(last)
    growth = (l - m) / 1024
    print(f"[soak]   {c:<22}{line}   floor, middle->last third {growth:+.1f} MB "
          f"(peak {max(middle + last) / 1024:.0f} MB)")
    if l > m * 1.10 + 16 * 1024:
        failures.append(f"{c}: memory floor grew from {m/1024:.0f} MB to {l/1024:.0f} MB between the middle and last third")

# Latency, frames, tasks and losses from bench_latency.
bench = open(f"{work}/logs/bench.log").read()
# The fusion's state size at the same times (bench_latency's progress lines, every 10 s): its
# memory follows the number of hypotheses it tracks.
tracked = [(float(t), int(n)) for t, n in re.findall(r"\[bench_latency\] (\d+) s: .*?(\d+) hypotheses tracked", bench)]
if tracked:
    at = lambda s: next((f"{n:5d}" for t, n in reversed(tracked) if t <= s), "    -")  # the latest by then
    line = "  ".join(at(s) for s in times)
    print(f"[soak]   {'(hypotheses tracked)':<22}{line}")
for r in csv.DictReader(open(f"{work}/latency.csv")):
    if r["metric"] in ("from_camera", "task", "compute"):
        print(f"[soak] {r['metric']:<11} {r['stage']:<18} n {r['samples']:>5}  p50 {float(r['p50_us'])/1e3:8.1f} ms  "
              f"p99 {float(r['p99_us'])/1e3:8.1f} ms  max {float(r['max_us'])/1e3:8.1f} ms")
m = re.search(r"camera frames seen (\d+), perceived (\d+).*plans (\d+) ok, (\d+) failed", bench)
if not m:
    failures.append("bench_latency printed no frame summary")
else:
    seen, perceived, ok, failed = map(int, m.groups())
    print(f"[soak] camera frames {seen} ({seen / max(1, seconds - 20):.1f} Hz), perceived {perceived}: "
          f"{seen - perceived} dropped by perception (best effort, newest first); tasks planned {ok}, failed {failed}")
    if perceived == 0:
        failures.append("perception perceived no frame")
    elif seen < 1.5 * perceived:
        failures.append(f"the camera published only {seen} frames for {perceived} perceived: held back by its consumers")
m = re.search(r"tasks sent (\d+), answered (\d+), unanswered (\d+) of which sent over 40 s before the end (\d+)", bench)
if not m:
    failures.append("bench_latency printed no task summary")
else:
    sent, answered, unanswered, lost = map(int, m.groups())
    print(f"[soak] tasks sent {sent}, answered {answered}, unanswered {unanswered} (lost: {lost})")
    if lost:
        failures.append(f"{lost} task(s) sent over 40 s before the end were never answered")
# Commands (reliable, keep all) must lose nothing. On the keep-last-1 state topics Fast DDS counts
# a sample its writer replaced by a newer one before this reader got it as lost: what keep-last
# means (the latest result wins), reported, not failed; so are the best-effort camera frames.
commands = ("/afford/task", "/afford/reach_request", "/afford/reach_plan", "/afford/grasp_demonstrations")
for comp, name, value in re.findall(r"\[bench_latency\] (\S+): (samples_lost \S+.*?) = (\d+)", bench):
    if any(name.endswith(" " + c) for c in commands):
        failures.append(f"{comp} lost {value} samples on a command topic ({name})")
    else:
        print(f"[soak] {comp}: {value} sample(s) superseded or dropped on {name.split(' ', 1)[1]} (keep last / best effort)")
if failures:
    print("[soak] FAIL: " + "; ".join(failures))
    sys.exit(1)
print("[soak] PASS")
PY
