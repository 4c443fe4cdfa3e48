#!/usr/bin/env bash
# The pipeline on your own data, with a task given on the command line:
#   launch_scripts/run_user_data.sh TASK FILE_OR_DIR... [-- afford_pipeline options]
#   launch_scripts/run_user_data.sh TASK --topic      (clouds from your /afford/camera/points)
# Examples:
#   launch_scripts/run_user_data.sh Sp ../shared/data/mosd/learn/learn0.pcd -- --base-pose -0.6 0 0 0 0 0 1
#   launch_scripts/run_user_data.sh G-Pr --topic -- --end-effector right_hand
#   launch_scripts/run_user_data.sh G-Pr depth.png -- --fx 535.4 --fy 539.2 --cx 320.1 --cy 247.6 --depth-scale 0.0002
# The stability maps are built once as in run.sh. A file's camera pose is --camera-pose when
# given, else a PCD's VIEWPOINT, else estimated from the floor or table in view (world z up, that
# plane at z = --support-height, the robot at the origin standing where the camera stands and
# facing what it sees); the log says which and what was estimated.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n 2,12p "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
[[ $# -ge 2 ]] || { sed -n 2,12p "$0" | sed 's/^# \{0,1\}//'; exit 2; }
task="$1"; shift
inputs=()
while [[ $# -gt 0 && "$1" != "--" ]]; do inputs+=("$1"); shift; done
[[ "${1:-}" == "--" ]] && shift
"$root/launch_scripts/setup.sh"
bin="${AFFORD_BUILD_DIR:-$root/build}/bin"
maps="${AFFORD_BUILD_DIR:-$root/build}/maps"
export AFFORD_QOS_FILE="${AFFORD_QOS_FILE:-$root/qos/afford_qos.xml}"
for hand in left_hand right_hand; do
  "$bin/afford_reachability" build-map --end-effector "$hand" --samples 1000000 --out "$maps/$hand.map" \
    --replace-stale --log-level warn >/dev/null
done
source_args=()
if [[ "${inputs[0]}" == "--topic" ]]; then source_args=(--no-source); else
  for i in "${inputs[@]}"; do source_args+=(--input "$i"); done
fi
exec "$bin/afford_pipeline" "${source_args[@]}" --task "$task" --left-hand-map "$maps/left_hand.map" \
  --right-hand-map "$maps/right_hand.map" --out "${AFFORD_BUILD_DIR:-$root/build}/run" "$@"
