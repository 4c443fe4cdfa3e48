#!/usr/bin/env bash
# One fuzz target for a bounded time: FUZZER SEEDS CORPUS ARTIFACTS SECONDS. The corpus grows in
# the build tree from run to run; a crashing input is kept as ARTIFACTS/<target>-crash-<sha1>
# (replay it: FUZZER FILE) and fails the test. Memory per input is bounded at 2 GB, time at 10 s.
set -euo pipefail
fuzzer="$1" seeds="$2" corpus="$3" artifacts="$4" seconds="$5"
name="$(basename "$fuzzer")"
mkdir -p "$corpus" "$artifacts"
[[ -d "$seeds" ]] || { echo "no seeds at $seeds (Fuzz.Seeds makes them)"; exit 1; }
echo "[fuzz] $name for $seconds s from $(ls "$seeds" | wc -l) seed(s), corpus $corpus ($(ls "$corpus" | wc -l) inputs)"
set +e
"$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 -print_final_stats=1 \
  -artifact_prefix="$artifacts/${name#fuzz_}-" "$corpus" "$seeds" 2>"$artifacts/$name.log"
status=$?
set -e
grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|^#[0-9]+.*DONE|ERROR|SUMMARY|==[0-9]+==" "$artifacts/$name.log" | tail -20
echo "[fuzz] $name: exit $status, corpus now $(ls "$corpus" | wc -l) inputs"
exit $status
