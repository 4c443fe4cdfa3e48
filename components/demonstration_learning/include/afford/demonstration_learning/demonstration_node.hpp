// The demonstration learning DDS nodes.
//
// LearnedGraspNode (afford_demonstration_learning): grasps for novel objects.
//   in  /afford/primitives      afford_msgs/msg/PrimitiveArray   state: objects are the primitives
//       no larger than max_object_area / max_object_extent (world frame)
//   in  /tf, /tf_static         tf2_msgs/msg/TFMessage           tf, tf_static: X_WC, world_frame <-
//       camera_frame at the primitives' stamp
//   in  /afford/camera/pose     geometry_msgs/msg/PoseStamped    state: X_WC when /tf gives none (else
//       camera_pose)
//   out /afford/learned_grasps  afford_msgs/msg/AffordanceArray  state: `candidates` per object
//       (eq. 16), label `label`, source SOURCE_LEARNED, certainty p(z | b) (eq. 17), one
//       end-effector pose each, the object's primitive id
//   out /afford/status          counters frames_processed, frames_dropped, frames_rejected,
//       bad_inputs, objects, candidates, predict_us
// DemonstrationRecorder (afford_demonstration_learning record): appends every
//   afford_msgs/msg/GraspDemonstration on /afford/grasp_demonstrations (command QoS: reliable,
//   keep all) to a demonstration file, one line each, flushed; a malformed one is counted
//   (bad_inputs), named in last_error and not written.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/tf_buffer.hpp"
#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/demonstration_learning/model.hpp"

namespace afford::demonstration_learning {

struct LearnedGraspParams {
  std::string model;  // trained model file (afford_demonstration_learning train)
  std::string world_frame = "world";
  std::vector<double> camera_pose;  // X_WC x y z qx qy qz qw until /afford/camera/pose arrives
  std::string camera_frame = "camera_optical";
  tf::TfParams tf;
  double focal = 580.0;            // px, the camera's focal length (blob features are in px^2)
  int candidates = 6;              // per object; the paper's 6
  bool average_prior = false;      // eq. 18 instead of eq. 17's uniform prior over affordances
  double max_object_area = 0.15;   // m^2
  double max_object_extent = 0.4;  // m
  std::string label = "G";         // the hierarchy's grasp label, so fusion treats them alike
  std::uint64_t seed = 1;
  template <class V>
  void visit(V& v) {
    v("model", model, "trained model file");
    v("world_frame", world_frame, "frame_id of the primitives and of the output");
    v("camera_pose", camera_pose, "X_WC x y z qx qy qz qw when none is published on /afford/camera/pose");
    v("camera_frame", camera_frame, "the camera's frame in /tf (the clouds' frame_id)");
    v("tf", tf,
      "X_WC from /tf: world_frame <- camera_frame at the primitives' stamp, before /afford/camera/pose");
    v("focal", focal, "focal length [px] for the blob features");
    v("candidates", candidates, "grasps per object (paper: 6)");
    v("average_prior", average_prior, "p(z) from the training objects (eq. 18) instead of uniform (eq. 17)");
    v("max_object_area", max_object_area, "primitives larger than this [m^2] are not objects");
    v("max_object_extent", max_object_extent, "primitives longer than this [m] are not objects");
    v("label", label, "affordance label of the candidates");
    v("seed", seed, "random seed of the candidates");
  }
};

struct LearnedGraspNodeState;

class LearnedGraspNode : public dds::Component<LearnedGraspNodeState> {
 public:
  // Throws InvalidInput for bad parameters or a model file that does not load.
  LearnedGraspNode(const LearnedGraspParams& params, const dds::NodeOptions& options);
  ~LearnedGraspNode();
  std::uint64_t run(std::uint64_t max_frames = 0);
};

struct DemonstrationRecorderState;

class DemonstrationRecorder : public dds::Component<DemonstrationRecorderState> {
 public:
  // Appends to `path` (created if missing). Throws InvalidInput when it cannot be opened.
  DemonstrationRecorder(const std::string& path, const dds::NodeOptions& options);
  ~DemonstrationRecorder();
  // Records until shutdown or `max_demonstrations` were written (0: no limit); returns them.
  std::uint64_t run(std::uint64_t max_demonstrations = 0);
};

}  // namespace afford::demonstration_learning
