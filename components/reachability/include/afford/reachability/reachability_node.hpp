// The reachability DDS node. Ports:
//   in  /afford/hypotheses       afford_msgs/msg/HypothesisArray   state (world frame)
//   in  /tf, /tf_static          tf2_msgs/msg/TFMessage            tf, tf_static: X_WB, world_frame
//       <- base_frame, the newest (re-scored when the base moves by 5 mm or 0.3 degrees)
//   in  /afford/robot/base_pose  geometry_msgs/msg/PoseStamped     state: X_WB when /tf gives none
//       (else the base_pose parameter)
//   out /afford/reachable        afford_msgs/msg/HypothesisArray   state: H_R (eq. 13), each
//       with its stability per end effector (eq. 12) and the hotspot flag (eq. 14); re-published
//       when the base pose changes (hypotheses are re-scored, not dropped)
//   out /afford/reachability/markers  visualization_msgs/msg/MarkerArray  state: eq. 11's
//       projection of every map as a CUBE_LIST at the base pose (for rviz2); re-published when
//       the base moves
//   out /afford/status           afford_msgs/msg/ComponentStatus   status: counters
//       frames_processed, frames_dropped, frames_rejected, bad_inputs, base_pose_updates,
//       hypotheses, reachable, hotspots and the last scoring's time score_us.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/reachability/reachable.hpp"

namespace afford::reachability {

// One end effector's map and the affordance labels it scores; an empty map leaves it out.
struct EndEffectorMapParams {
  std::string map;
  std::vector<std::string> labels{"*"};
  template <class V>
  void visit(V& v) {
    v("map", map, "stability map file (afford_reachability build-map); empty: not used");
    v("labels", labels, "affordance labels it scores; * = every unimanual label");
  }
};

struct ReachabilityNodeParams {
  std::string robot;  // URDF; empty: the humanoid shipped in robots/
  std::string world_frame = "world";
  std::string base_frame = "base_footprint";
  std::vector<double> base_pose{0, 0, 0, 0, 0, 0, 1};
  tf::TfParams tf;
  bool publish_unreachable = false;
  bool markers = true;
  double marker_min_value = 0.0;
  EndEffectorMapParams left_hand, right_hand;
  EndEffectorMapParams left_foot{"", {"Sp"}}, right_foot{"", {"Sp"}};
  ReachabilityParams reachability;

  template <class V>
  void visit(V& v) {
    v("robot", robot, "robot URDF; empty: robots/afford_humanoid.urdf");
    v("world_frame", world_frame, "frame_id of the hypotheses");
    v("base_frame", base_frame,
      "the base frame B in /tf: on the floor, z up, between the soles (REP 105's base_footprint)");
    v("base_pose", base_pose, "X_WB x y z qx qy qz qw until /tf or /afford/robot/base_pose says otherwise");
    v("tf", tf, "X_WB from /tf: world_frame <- base_frame, before /afford/robot/base_pose");
    v("publish_unreachable", publish_unreachable, "also publish hypotheses outside H_R (eq. 13)");
    v("markers", markers, "publish the maps' eq. 11 projection on /afford/reachability/markers");
    v("marker_min_value", marker_min_value, "leave out voxels whose eq. 11 value is at most this");
    v("left_hand", left_hand, "");
    v("right_hand", right_hand, "");
    v("left_foot", left_foot, "");
    v("right_foot", right_foot, "");
    v("reachability", reachability, "");
  }
};

struct ReachabilityNodeState;

class ReachabilityNode : public dds::Component<ReachabilityNodeState> {
 public:
  // Throws InvalidInput for bad parameters, a URDF or map that does not load, or a map of another
  // robot or end effector.
  ReachabilityNode(const ReachabilityNodeParams& params, const dds::NodeOptions& options);
  ~ReachabilityNode();

  // Scores until shutdown or `max_frames` publications (0: no limit); returns the publications.
  std::uint64_t run(std::uint64_t max_frames = 0);
};

}  // namespace afford::reachability
