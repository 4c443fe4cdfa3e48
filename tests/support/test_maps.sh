#!/usr/bin/env bash
# The stability maps of both hands for the tests that run the pipeline: OUT_DIR/{left,right}_hand.map,
# built once per directory (1M samples, as run.sh builds them: at 200k the orientations of a hand
# closing on the valve's rim from the front, 18 cm to the side, were not sampled at all, so the
# valve turn was unreachable; 17 s for both here; reused while the robot description is
# unchanged). Usage: test_maps.sh BIN_DIR OUT_DIR
set -euo pipefail
bin="$1"; out="$2"
mkdir -p "$out"
for hand in left_hand right_hand; do
  "$bin/afford_reachability" build-map --end-effector "$hand" --samples 1000000 --out "$out/$hand.map" \
    --replace-stale --log-level warn >/dev/null
done
