// The scene_source DDS node. Ports (README.md lists them):
//   out /afford/camera/points  sensor_msgs/msg/PointCloud2   sensor_stream
//   out /afford/camera/imu     sensor_msgs/msg/Imu           sensor_stream (when gravity is known)
//   out /afford/camera/pose    geometry_msgs/msg/PoseStamped state (X_WC: synthetic camera, or a file's
//                              configured, VIEWPOINT or estimated pose, with every frame)
//   out /afford/status         afford_msgs/msg/ComponentStatus status (from dds::Node)
#pragma once

#include <chrono>
#include <memory>

#include "afford/dds/node.hpp"
#include "afford/dds/ports.hpp"
#include "afford/scene_source/source.hpp"

namespace afford::scene_source {

class SceneSourceNode {
 public:
  SceneSourceNode(const SceneSourceParams& params, const dds::NodeOptions& options);
  ~SceneSourceNode();

  // Publishes frames at params.rate_hz until shutdown is requested or the inputs run out.
  // A bad file is reported (log, ComponentStatus) and skipped. Returns frames published.
  std::uint64_t run();

  dds::Node& node() { return *node_; }
  const FrameSource& frame_source() const { return *source_; }

 private:
  // Writes frame `index` to params_.save_directory; a failure is reported, not fatal.
  void save(std::uint64_t index, const Frame& frame);
  void publish_file_pose(const Frame& frame, std::chrono::system_clock::time_point stamp);

  struct Writers;
  SceneSourceParams params_;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<Writers> writers_;
};

}  // namespace afford::scene_source
