#!/usr/bin/env bash
# The pipeline on your own data, with a task given on the command line:
#   launch_scripts/run_user_data.sh TASK FILE_OR_DIR... [-- afford_pipeline options]
#   launch_scripts/run_user_data.sh TASK --topic      (clouds from your /afford/camera/points)
# Examples:
#   launch_scripts/run_user_data.sh Sp ../shared/data/mosd/learn/learn0.pcd -- --base-pose -0.6 0 0 0 0 0 1
#   launch_scripts/run_user_data.sh G-Pr --topic -- --end-effector right_hand
# The stability maps are built once as in run.sh. Files give no camera pose: perception finds the
# up direction itself (see components/perception/README.md), and the world frame is the camera's.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[[ $# -ge 2 ]] || { sed -n 2,9p "$0"; exit 2; }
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
