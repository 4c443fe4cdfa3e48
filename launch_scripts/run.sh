#!/usr/bin/env bash
# The main job: install, build, then run the whole pipeline on the built-in default scene in one
# process (afford_pipeline) with a default task, and show the result: a summary of primitives,
# affordances, fused and reachable hypotheses, the selected target and the reach plan, and two
# PNG pictures (the scene's affordances by label; the robot carrying out the plan). The plan is
# then executed on a simulated joint_trajectory_controller (afford_sim_controller's
# FollowJointTrajectory action, in the same process) and the task asked again: the summary shows
# the execution's outcome, the joint state it left, and the second plan starting there
# (AFFORD_EXECUTE=0 leaves the plan unexecuted).
#
# The default is the valve scene with the task Bi-Tn (turn the valve with both hands): the robot
# stands 0.43 m in front of the wheel. AFFORD_SCENARIO=box_lift lifts a box from the table instead
# (scene, task and stance of that scenario of afford_eval planning: valve_turn, ladder_rung,
# box_lift, wall_lean, handrail); AFFORD_SCENE=wall AFFORD_TASK=Ln AFFORD_BASE_POSE="0.45 0 0"
# (x y yaw in degrees, or x y z qx qy qz qw) choose each part yourself.
# run_processes.sh runs the same pipeline as one process per component; run_user_data.sh on your
# own files or topic.
#
# Usage: run.sh [--help] [afford_pipeline options]. With options (e.g. --scene wall --task Ln
# --base-pose 0.45 0 0 0 0 0 1) they replace the default scene, task and stance; the maps, the
# output folder and the domain are still run.sh's. `run.sh --help` also lists afford_pipeline's.
#
# Environment: AFFORD_SCENARIO (a scenario's name), AFFORD_SCENE (default: valve), AFFORD_TASK
# (default: Bi-Tn), AFFORD_BASE_POSE (X_WB, default "0.62 0 0"), AFFORD_MAP_SAMPLES (default:
# 1000000 per hand), AFFORD_EXECUTE (default 1), ROS_DOMAIN_ID (default: 42), plus those of setup.sh.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
  if [[ -x "${AFFORD_BUILD_DIR:-$root/build}/bin/afford_pipeline" ]]; then
    echo; "${AFFORD_BUILD_DIR:-$root/build}/bin/afford_pipeline" --help
  fi
  exit 0
fi
"$root/launch_scripts/setup.sh"
bin="${AFFORD_BUILD_DIR:-$root/build}/bin"
out="${AFFORD_BUILD_DIR:-$root/build}/run"
maps="${AFFORD_BUILD_DIR:-$root/build}/maps"
mkdir -p "$out"
export AFFORD_QOS_FILE="${AFFORD_QOS_FILE:-$root/qos/afford_qos.xml}"
read -r -a base_pose <<<"${AFFORD_BASE_POSE:-0.62 0 0}"

# Stability maps of both hands (whole-body paper III-B): built once, then reused; rebuilt when
# the robot description changed.
for hand in left_hand right_hand; do
  [[ -f "$maps/$hand.map" ]] ||
    echo "[run] reachability: building the $hand stability map (${AFFORD_MAP_SAMPLES:-1000000} samples, once) -> $maps/$hand.map"
  "$bin/afford_reachability" build-map --end-effector "$hand" --samples "${AFFORD_MAP_SAMPLES:-1000000}" \
    --out "$maps/$hand.map" --replace-stale --log-level warn >/dev/null
done

job=("$@")
if [[ ${#job[@]} -eq 0 && -n "${AFFORD_SCENARIO:-}" ]]; then
  job=(--scenario "$AFFORD_SCENARIO" --log-level warn)
  [[ "${AFFORD_EXECUTE:-1}" == 1 ]] && job+=(--execute)
  [[ -n "${AFFORD_SCENE:-}" ]] && job+=(--scene "$AFFORD_SCENE")
  [[ -n "${AFFORD_TASK:-}" ]] && job+=(--task "$AFFORD_TASK")
  [[ -n "${AFFORD_BASE_POSE:-}" ]] && job+=(--base-pose "${base_pose[@]}")
  echo "[run] afford_pipeline ${job[*]}"
elif [[ ${#job[@]} -eq 0 ]]; then
  job=(--scene "${AFFORD_SCENE:-valve}" --task "${AFFORD_TASK:-Bi-Tn}" --base-pose "${base_pose[@]}" --log-level warn)
  [[ "${AFFORD_EXECUTE:-1}" == 1 ]] && job+=(--execute)
  echo "[run] afford_pipeline: scene '${AFFORD_SCENE:-valve}', task '${AFFORD_TASK:-Bi-Tn}', robot at X_WB = ${base_pose[*]}"
else
  echo "[run] afford_pipeline ${job[*]}"
fi
status=0
"$bin/afford_pipeline" --domain "${ROS_DOMAIN_ID:-42}" --left-hand-map "$maps/left_hand.map" \
  --right-hand-map "$maps/right_hand.map" --out "$out" "${job[@]}" || status=$?
exit "$status"
