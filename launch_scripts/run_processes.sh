#!/usr/bin/env bash
# The same pipeline as run.sh, one process per component: install, build, then scene_source publishing the synthetic table scene over DDS,
# afford_perception turning it into primitives, surface patches and an occupancy map,
# afford_affordance_hierarchy evaluating Table II's affordances on the primitives,
# afford_hypothesis_fusion fusing them (and the patches) over frames into tracked hypotheses,
# afford_reachability keeping those the humanoid standing in front of the table reaches stably
# (stability maps of both hands, built once into build/maps), afford_demonstration_learning
# proposing grasps for the objects from a model learned once from the synthetic grasping world's
# demonstrations (build/models), afford_reach_planner and afford_execution_planning answering the
# task, which `afford_pipeline --observe` sends and summarizes, and afford_monitor printing what
# arrives (topics, DDS types, points, primitives, affordances, hypotheses, reachable ones, rates).
#
# Environment: AFFORD_SCENE (default: valve), AFFORD_TASK (default: Bi-Tn), AFFORD_SECONDS (default: 5), ROS_DOMAIN_ID
# (default: 42), AFFORD_MAP_SAMPLES (default: 1000000 per hand), AFFORD_BASE_POSE (X_WB, default:
# 0.65 m in front of the table, facing it), AFFORD_REALTIME=1 for the real-time profile (below),
# plus those of setup.sh.
#
# The real-time profile (AFFORD_REALTIME=1): every process gets --realtime (shared-memory-only
# participant; deadline, liveliness and preallocated-history QoS, with missed deadlines and lost
# liveliness counted in each ComponentStatus), --mlockall and a CPU (alternating over the
# machine's CPUs). SCHED_FIFO goes only to the processes that wait more than they compute:
# scene_source (80, the camera), afford_pipeline --observe (45) and the monitor (40). A
# compute-bound component at SCHED_FIFO takes its CPU from everything else on it, its own DDS
# threads included: with perception and the hierarchy at SCHED_FIFO on a 2-CPU machine, the machine
# stopped answering for minutes. AFFORD_RT_PRIORITY_<component>=N (e.g.
# AFFORD_RT_PRIORITY_perception=60) sets one anyway, for a machine with CPUs to spare. Without
# CAP_SYS_NICE / CAP_IPC_LOCK (or rtprio and memlock limits) each component logs a warning naming
# the setting and runs on without it.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/launch_scripts/setup.sh"
bin="${AFFORD_BUILD_DIR:-$root/build}/bin"
out="${AFFORD_BUILD_DIR:-$root/build}/run"
mkdir -p "$out"
export AFFORD_QOS_FILE="${AFFORD_QOS_FILE:-$root/qos/afford_qos.xml}"
domain="${ROS_DOMAIN_ID:-42}"
scene="${AFFORD_SCENE:-valve}"
task="${AFFORD_TASK:-Bi-Tn}"
seconds="${AFFORD_SECONDS:-5}"
maps="${AFFORD_BUILD_DIR:-$root/build}/maps"
map_samples="${AFFORD_MAP_SAMPLES:-1000000}"
read -r -a base_pose <<<"${AFFORD_BASE_POSE:-0.62 0 0 0 0 0 1}"

# Stability maps of both hands (whole-body paper III-B): built once, then reused (build-map finds
# them complete); rebuilt when the robot description changed (the node refuses stale maps).
for hand in left_hand right_hand; do
  [[ -f "$maps/$hand.map" ]] ||
    echo "[run] reachability: building the $hand stability map ($map_samples samples, once) -> $maps/$hand.map"
  "$bin/afford_reachability" build-map --end-effector "$hand" --samples "$map_samples" --out "$maps/$hand.map" \
    --replace-stale --log-level warn >/dev/null
done

# rt COMPONENT PRIORITY INDEX: the real-time options of one process (nothing without
# AFFORD_REALTIME=1); PRIORITY 0 = normal scheduling unless AFFORD_RT_PRIORITY_<component> says.
cpus=$(nproc)
rt() {
  [[ "${AFFORD_REALTIME:-0}" == 1 ]] || return 0
  local override="AFFORD_RT_PRIORITY_$1"
  echo "--realtime --mlockall --rt-priority ${!override:-$2} --cpu-affinity $(( $3 % cpus ))"
}
[[ "${AFFORD_REALTIME:-0}" == 1 ]] && echo "[run] real-time profile: SHM-only QoS with deadlines, mlockall, CPUs shared out over $cpus, SCHED_FIFO for the camera and the observers"

# Every process started below is stopped when this script exits, however it exits.
pids=()
trap 'kill "${pids[@]}" 2>/dev/null || true' EXIT

echo "[run] scene_source: synthetic '$scene' scene at 10 Hz on DDS domain $domain; ground truth: $out/ground_truth.json"
"$bin/afford_scene_source" --domain "$domain" $(rt scene_source 80 0) --scene "$scene" --rate 10 \
  --ground-truth "$out/ground_truth.json" &
pids+=($!)
echo "[run] perception: primitives, patches and occupancy in the world frame (X_WC from scene_source)"
"$bin/afford_perception" --domain "$domain" $(rt perception 0 1) &
pids+=($!)
echo "[run] affordance_hierarchy: Table II for ARMAR-III on the primitives within 2.5 m of the robot, certainties >= 0.5"
"$bin/afford_affordance_hierarchy" --domain "$domain" $(rt affordance_hierarchy 0 0) --action-radius 2.5 \
  --base-pose "${base_pose[@]}" &
pids+=($!)
echo "[run] hypothesis_fusion: affordances and patches fused over frames (UKF on R3xSO(3), existence HMM)"
"$bin/afford_hypothesis_fusion" --domain "$domain" $(rt hypothesis_fusion 0 1) &
pids+=($!)
model="${AFFORD_BUILD_DIR:-$root/build}/models/grasp_model.json"
if [[ ! -f "$model" ]]; then
  echo "[run] demonstration_learning: learning grasp affordances from the synthetic world's demonstrations (once) -> $model"
  mkdir -p "$(dirname "$model")"
  "$bin/afford_demonstration_learning" synthesize --out "$(dirname "$model")/synthetic_demonstrations.txt" --log-level warn
  "$bin/afford_demonstration_learning" train --demonstrations "$(dirname "$model")/synthetic_demonstrations.txt" \
    --out "$model" --log-level warn
fi
echo "[run] demonstration_learning: 6 learned grasps per object primitive on /afford/learned_grasps (eqs. 16-18)"
"$bin/afford_demonstration_learning" --domain "$domain" $(rt demonstration_learning 0 0) --model "$model" &
pids+=($!)
echo "[run] reachability: hypotheses the humanoid reaches stably from X_WB = ${base_pose[*]} (eqs. 12-14)"
"$bin/afford_reachability" --domain "$domain" $(rt reachability 0 0) --base-pose "${base_pose[@]}" \
  --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map" &
pids+=($!)

echo "[run] reach_planner and execution_planning: the task '$task' becomes a collision-free reach"
"$bin/afford_reach_planner" --domain "$domain" $(rt reach_planner 0 1) --base-pose "${base_pose[@]}" &
pids+=($!)
"$bin/afford_execution_planning" --domain "$domain" $(rt execution_planning 0 0) --base-pose "${base_pose[@]}" --task-timeout 20 &
pids+=($!)
"$bin/afford_pipeline" --observe --domain "$domain" $(rt pipeline 45 1) --task "$task" --base-pose "${base_pose[@]}" --out "$out" --seconds 90 &
observer=$!

echo "[run] afford_monitor: listening for $seconds s"
"$bin/afford_monitor" --domain "$domain" $(rt monitor 40 0) --duration "$seconds" --json "$out/monitor.json" \
  --snapshot "$out/snapshot.png"
wait "$observer" || true
kill -INT "${pids[@]}" 2>/dev/null || true
wait "${pids[@]}" 2>/dev/null || true
trap - EXIT
echo "[run] summary written to $out/monitor.json"
