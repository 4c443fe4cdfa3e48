#!/usr/bin/env bash
# The stability maps of both hands for the tests that run the pipeline: OUT_DIR/{left,right}_hand.map,
# built once per directory (a coarse 200k samples: enough for the wall lean and the valve turn of
# the tests; reused while the robot description is unchanged). Usage: test_maps.sh BIN_DIR OUT_DIR
set -euo pipefail
bin="$1"; out="$2"
mkdir -p "$out"
for hand in left_hand right_hand; do
  "$bin/afford_reachability" build-map --end-effector "$hand" --samples 200000 --out "$out/$hand.map" \
    --replace-stale --log-level warn >/dev/null
done
