// The perception DDS node. Ports:
//   in  /afford/camera/points  sensor_msgs/msg/PointCloud2        sensor_stream
//   in  /afford/camera/imu     sensor_msgs/msg/Imu                sensor_stream (gravity = up)
//   in  /tf, /tf_static        tf2_msgs/msg/TFMessage             tf, tf_static (X_WC: world_frame <-
//       the cloud's frame_id at its stamp; bad transforms counted as bad_transforms)
//   in  /afford/camera/pose    geometry_msgs/msg/PoseStamped      state (X_WC when /tf gives none;
//       else the parameter)
//   out /afford/primitives     afford_msgs/msg/PrimitiveArray     state
//   out /afford/patches        afford_msgs/msg/SurfacePatchArray  state
//   out /afford/occupancy      octomap_msgs/msg/Octomap           state
//   out /afford/status         afford_msgs/msg/ComponentStatus    status: counters frames_processed,
//       frames_dropped, bad_inputs, frames_rejected, and the last frame's stage times
//       stage_us_{planes,curved,describe,surface,patches,occupancy,total}.
// Clouds are processed on a worker thread, newest first: a cloud arriving while one is being
// processed replaces the waiting one (counted as dropped), so a slow frame never blocks DDS.
#pragma once

#include <atomic>
#include <memory>

#include "afford/dds/node.hpp"
#include "afford/dds/worker.hpp"
#include "afford/perception/pipeline.hpp"

namespace afford::perception {

struct PerceptionNodeState;

class PerceptionNode : public dds::Component<PerceptionNodeState> {
 public:
  PerceptionNode(const PerceptionParams& params, const dds::NodeOptions& options);
  ~PerceptionNode();

  // Processes clouds until shutdown is requested, or until `max_frames` were processed (0: no
  // limit). Returns the frames processed.
  std::uint64_t run(std::uint64_t max_frames = 0);
};

}  // namespace afford::perception
