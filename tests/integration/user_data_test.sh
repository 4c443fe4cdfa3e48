#!/usr/bin/env bash
# ctest Pipeline.UserScansPlanWithoutAPose: afford_pipeline on real scans as a user runs it, with
# no camera pose given. What must hold:
#   1. A labelled tabletop scan (mOSD learn0) and a carton on a level surface (PCL
#      milk_cartoon_all_small_clorox), neither with a camera pose: the pose is estimated from the
#      support plane, logged, and the task G-Pr is planned (exit 0, SUCCESS). The same for the
#      NYU basement's raw Kinect disparity with its intrinsics and the task Hd: its
#      stance stands on floor the camera saw, not behind the wall beside it.
#   2. Careless input fails at once with the reason: an unknown label lists the known ones; a file
#      that cannot be read stops the run ("none of the inputs could be read"); a file in which no
#      surface can be stood on stops it ("no input has a camera pose"); afford_scene_source --once
#      exits non-zero when it published nothing.
# Each pipeline run ends at its answer; --seconds is only the deadline for a loaded machine.
# Usage: user_data_test.sh BIN_DIR WORK_DIR DATA_DIR (the real scans; exit 77 = skipped without them)
set -euo pipefail
bin="$1"; work="$2"; data="${AFFORD_DATA_DIR:-$3}"
domain="${AFFORD_USER_DATA_DOMAIN:-207}"
maps="${AFFORD_TEST_MAPS:?the stability maps of the Pipeline.Maps fixture}"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "[user_data] FAIL: $*"; exit 1; }
common=(--domain "$domain" --transport loopback --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map")

# 2. Fail fast (no real data needed).
set +e
"$bin/afford_pipeline" "${common[@]}" --task Grasp --out "$work/run" >"$work/label.log" 2>&1
status=$?
set -e
[[ $status -ne 0 ]] || fail "an unknown label was accepted"
grep -q "known labels: G-Pl, G-Pr" "$work/label.log" || fail "the unknown label's error lists no labels: $(tail -2 "$work/label.log")"
echo "[user_data] unknown label refused with the known ones listed"

printf 'VERSION .7\nFIELDS x y z\nbroken' >"$work/broken.pcd"
set +e
"$bin/afford_pipeline" "${common[@]}" --task G-Pr --input "$work/broken.pcd" --seconds 300 --out "$work/run" \
  >"$work/broken.log" 2>&1
status=$?
set -e
[[ $status -eq 3 ]] || fail "an unreadable file: exit $status, expected 3"
grep -q "none of the inputs could be read" "$work/broken.log" || fail "an unreadable file: no reason given: $(tail -3 "$work/broken.log")"
echo "[user_data] unreadable input stops the run with the reason"

set +e
"$bin/afford_scene_source" --domain "$domain" --transport loopback --input "$work/broken.pcd" --once >"$work/source.log" 2>&1
status=$?
set -e
[[ $status -ne 0 ]] || fail "afford_scene_source --once exited 0 although it published nothing"
echo "[user_data] afford_scene_source --once: exit $status when nothing could be read"

# A wall 2 m in front of the camera, 120 x 90 organized points: nothing to stand on.
{
  printf 'VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 120\nHEIGHT 90\nPOINTS 10800\nDATA ascii\n'
  awk 'BEGIN { for (v = 0; v < 90; v++) for (u = 0; u < 120; u++) printf "%.3f %.3f 2.0\n", (u - 60) * 0.01, (v - 45) * 0.01 }'
} >"$work/wall.pcd"
set +e
"$bin/afford_pipeline" "${common[@]}" --task G-Pr --input "$work/wall.pcd" --seconds 300 --out "$work/run" >"$work/wall.log" 2>&1
status=$?
set -e
[[ $status -eq 3 ]] || fail "a scan without a support plane: exit $status, expected 3"
grep -q "no input has a camera pose" "$work/wall.log" || fail "a scan without a support plane: no reason given: $(tail -3 "$work/wall.log")"
echo "[user_data] a scan with nothing to stand on stops the run with the reason"

# 1. Real scans, no pose given: TASK FILE [OPTIONS...], one per line.
scans=("G-Pr mosd/learn/learn0.pcd"
       "G-Pr pcl/milk_cartoon_all_small_clorox.pcd"
       "Hd nyu_depth_v2/depth.pgm --depth-encoding kinect_disparity --fx 582.6 --fy 582.7 --cx 313.0 --cy 238.4")
for line in "${scans[@]}"; do
  read -r -a args <<<"$line"
  if [[ ! -f "$data/${args[1]}" ]]; then
    echo "[user_data] SKIPPED: real data not found at $data/${args[1]} (set AFFORD_DATA_DIR to the shared data folder)"
    exit 77
  fi
done
for line in "${scans[@]}"; do
  read -r -a args <<<"$line"
  task="${args[0]}" scan="${args[1]}"
  name="$(basename "${scan%.*}")"
  set +e
  "$bin/afford_pipeline" "${common[@]}" --task "$task" --input "$data/$scan" "${args[@]:2}" --seconds 300 \
    --out "$work/$name" >"$work/$name.log" 2>&1
  status=$?
  set -e
  grep -q "camera pose from estimated: up from the support plane" "$work/$name.log" ||
    fail "$scan: no estimated camera pose logged: $(grep -m2 'camera pose' "$work/$name.log")"
  [[ $status -eq 0 ]] || fail "$scan: exit $status: $(grep -E 'plan:|stopped' "$work/$name.log")"
  grep -q "plan:               SUCCESS" "$work/$name.log" || fail "$scan: no plan for $task"
  [[ -s "$work/$name/plan.png" ]] || fail "$scan: no plan picture"
  echo "[user_data] $scan: $(grep -m1 -o 'camera pose from estimated: [^;]*' "$work/$name.log" | cut -c1-120)"
  echo "[user_data] $scan: $(grep -m1 -o 'stance for .*' "$work/$name.log" | cut -c1-200)"
  echo "[user_data] $scan: $task $(grep 'plan:' "$work/$name.log" | sed 's/  */ /g')"
done
echo "[user_data] PASS"
