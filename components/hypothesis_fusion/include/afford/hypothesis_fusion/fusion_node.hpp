// The hypothesis fusion DDS node. Ports:
//   in  /afford/affordances     afford_msgs/msg/AffordanceArray    state (stream 0)
//   in  /afford/learned_grasps  afford_msgs/msg/AffordanceArray    state (stream 1)
//   in  /afford/patches         afford_msgs/msg/SurfacePatchArray  state (stream 2; the fusion
//       paper's patch heuristics give their affordances, pose = Local Curvature Frame)
//   in  /tf, /tf_static         tf2_msgs/msg/TFMessage             tf, tf_static: X_WF, the world
//       frame <- an input's frame_id at its stamp
//   in  /afford/camera/pose     geometry_msgs/msg/PoseStamped      state: X_WC by stamp when /tf
//       gives none (else the camera_pose parameter)
//   out /afford/hypotheses      afford_msgs/msg/HypothesisArray    state, after every input frame,
//       header = that frame's stamp and the world frame
//   out /afford/status          afford_msgs/msg/ComponentStatus    status: counters
//       frames_processed, frames_dropped, bad_inputs, frames_rejected, observations, matched,
//       created, duplicates, missed, removed, hypotheses, camera_poses_received and the last
//       step's time fuse_us.
// A message whose frame_id is not the world frame is taken in the camera frame and moved into
// the world with the camera pose nearest its stamp; with no camera pose known it is rejected
// (counted, named in last_error). An affordance or patch that does not decode is skipped and
// counted; the rest of its frame is fused.
// With snapshot_file set, the hypotheses are saved there every snapshot_period seconds and when
// the node stops, and restored when it starts (then published at once, so a restarted fusion
// keeps what it had fused). A snapshot that does not read (corrupt, another version) is reported
// and counted (snapshot_errors), and fusion starts empty.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford/hypothesis_fusion/patch_heuristics.hpp"

namespace afford::hypothesis_fusion {

struct FusionNodeParams {
  std::string world_frame = "world";
  std::vector<double> camera_pose;
  tf::TfParams tf;
  std::vector<std::string> inputs = {"affordances", "learned_grasps", "patches"};
  double publish_min_existence = 0.0;
  std::string snapshot_file;
  double snapshot_period = 5.0;
  FusionParams fusion;
  PatchHeuristicParams patch_heuristics;

  template <class Visitor>
  void visit(Visitor& v) {
    v("world_frame", world_frame, "frame_id of the world; other frame_ids are taken as the camera frame");
    v("camera_pose", camera_pose,
      "X_WC x y z qx qy qz qw when none is published on /afford/camera/pose; empty: none");
    v("tf", tf, "X_WF from /tf: world_frame <- an input's frame_id at its stamp, before /afford/camera/pose");
    v("inputs", inputs, "any of affordances, learned_grasps, patches");
    v("publish_min_existence", publish_min_existence, "publish hypotheses whose existence is at least this");
    v("snapshot_file", snapshot_file, "save the hypotheses here and restore them at start; empty: none");
    v("snapshot_period", snapshot_period, "save the snapshot this often [s]");
    v("fusion", fusion, "");
    v("patch_heuristics", patch_heuristics, "the fusion paper's Table I on /afford/patches");
  }
};

struct FusionNodeState;

class FusionNode : public dds::Component<FusionNodeState> {
 public:
  // Throws InvalidInput for bad parameters.
  FusionNode(const FusionNodeParams& params, const dds::NodeOptions& options);
  ~FusionNode();

  // Fuses input frames until shutdown is requested or `max_frames` were processed (0: no limit).
  // Returns the frames processed.
  std::uint64_t run(std::uint64_t max_frames = 0);
};

}  // namespace afford::hypothesis_fusion
