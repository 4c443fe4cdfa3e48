#!/usr/bin/env bash
# ctest Interop.Ros2PeerOnCycloneDds: the afford pipeline (Fast DDS) served to a ROS 2-style peer on
# Cyclone DDS. The peer replays the wall scene's frames on /afford/camera/points, gives the camera
# and base poses on /tf_static and the robot's joints on /joint_states as a ROS 2 robot does, asks
# for a lean (Ln) on /afford/task, checks every output topic field by field, that the plan starts
# at the joint state, and that every component is a ROS 2 node in ros_discovery_info whose
# readers and writers discovery knows; the pipeline runs as
# afford_pipeline --no-source --serve plus afford_visualizer (for /afford/markers).
# Both vendors talk unicast UDP on 127.0.0.1 only: Fast DDS's `loopback` profile, and a Cyclone
# configuration with the same peers.
#
# Usage: ros2_peer_test.sh BIN_DIR TEST_BIN_DIR WORK_DIR   (ctest passes them)
set -euo pipefail
bin="$1"; tests="$2"; work="$3"
domain="${AFFORD_INTEROP_DOMAIN:-181}"
mkdir -p "$work"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

# 1. Three frames of the wall scene, saved as binary PCD with the camera pose (on a domain of
#    their own, so nothing of the pipeline sees them being made).
rm -rf "$work/frames"
"$bin/afford_scene_source" --scene wall --count 3 --rate 20 --save "$work/frames" --domain $((domain + 1)) \
  --transport loopback --status-period 0 --log-level warn
frames=()
for f in "$work"/frames/*.pcd; do frames+=(--pcd "$f"); done
echo "[interop] $((${#frames[@]} / 2)) frames in $work/frames"

# 2. Stability maps of both hands: the suite's shared ones (AFFORD_TEST_MAPS, fixture Pipeline.Maps),
# built here when absent or stale.
maps="${AFFORD_TEST_MAPS:-$work/maps}"
"$(dirname "${BASH_SOURCE[0]}")/../support/test_maps.sh" "$bin" "$maps"

# A grasp model learned from the synthetic demonstrations, for /afford/learned_grasps.
"$bin/afford_demonstration_learning" synthesize --out "$work/demonstrations.txt" --log-level warn
"$bin/afford_demonstration_learning" train --demonstrations "$work/demonstrations.txt" --out "$work/grasp_model.json" \
  --log-level warn

# 3. The pipeline, then the visualizer.
common=(--transport loopback --domain "$domain" --log-level warn)
# The pipeline logs at info: its progress every 5 s and, every 30 s, how each of its participants
# is connected (what a failure needs to say which side stopped).
"$bin/afford_pipeline" --transport loopback --domain "$domain" --log-level info --no-source --serve --seconds 300 --base-pose 0.45 0 0 0 0 0 1 \
  --left-hand-map "$maps/left_hand.map" --right-hand-map "$maps/right_hand.map" \
  --grasp-model "$work/grasp_model.json" >"$work/pipeline.log" 2>&1 &
pids+=($!)
"$bin/afford_visualizer" "${common[@]}" >"$work/visualizer.log" 2>&1 &
pids+=($!)

# 4. The robot's joint state the peer publishes on /joint_states: every joint of the URDF at 0
#    (within its limits), the elbows bent by 0.3 rad, so that a plan that starts there did not
#    start from the planner's own neutral configuration.
joints=()
while read -r j; do joints+=(--joint "$j"); done < <(/usr/bin/python3 - "$(dirname "${BASH_SOURCE[0]}")/../../robots/afford_humanoid.urdf" <<'PY'
import sys, xml.etree.ElementTree as ET
for j in ET.parse(sys.argv[1]).getroot().iter("joint"):
    if j.get("type") == "fixed":
        continue
    lim = j.find("limit")
    lo, hi = float(lim.get("lower")), float(lim.get("upper"))
    v = min(max(0.0, lo), hi)
    if j.get("name").endswith("_elbow"):
        v = 0.3 if hi >= 0.3 else -0.3
    print(f"{j.get('name')}={v}")
PY
)
echo "[interop] ${#joints[@]} joint arguments for /joint_states"

# 5. The peer: Cyclone on the loopback interface, unicast discovery of the participants there.
export CYCLONEDDS_URI="<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>\
<AllowMulticast>false</AllowMulticast><MaxMessageSize>65000B</MaxMessageSize></General>\
<Internal><SocketReceiveBufferSize min=\"1MB\"/></Internal>\
<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>\
<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>"
status=0
"$tests/afford_ros2_peer" --domain "$domain" "${frames[@]}" --task Ln --rate 5 --seconds 240 --require-plan \
  --base-pose 0.45 0 0 0 0 0 1 "${joints[@]}" \
  --component perception --component affordance_hierarchy --component hypothesis_fusion --component reachability \
  --component execution_planning --component reach_planner --component visualizer \
  --component demonstration_learning || status=$?
if [[ $status -ne 0 ]]; then
  echo "[interop] the peer failed; the pipeline's log:"; tail -40 "$work/pipeline.log"
  # Where every thread of the pipeline stands: a stalled delivery shows as threads waiting in
  # Fast DDS or in a component's callback.
  if command -v gdb >/dev/null && kill -0 "${pids[0]}" 2>/dev/null; then
    timeout 60 gdb -p "${pids[0]}" -batch -ex "thread apply all bt 25" >"$work/pipeline_stacks.txt" 2>&1 || true
    echo "[interop] the pipeline's thread stacks: $work/pipeline_stacks.txt; the frames of its waiting threads:"
    grep -E "^#[0-9]+ .* in (afford::|eprosima::fastrtps::rtps::(RTPSReader|StatefulReader|StatelessReader|RTPSWriter|UDPChannel)|std::condition_variable|__lll_lock_wait|pthread_mutex_lock)" \
      "$work/pipeline_stacks.txt" | sed 's/ (.*//' | sort | uniq -c | sort -rn | head -20 || true
  fi
fi
exit $status
