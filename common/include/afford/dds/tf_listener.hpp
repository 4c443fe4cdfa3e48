// /tf and /tf_static into a tf::Buffer, as a ROS 2 node's tf2_ros::TransformListener does: /tf
// with ROS 2's tf QoS (reliable, volatile, keep last 100), /tf_static transient local so that a
// late joiner gets the robot's fixed transforms. Bad transforms are refused one by one (the rest
// of the message is kept), counted under "bad_transforms" and reported with their reason.
// A frame has one authority: its transforms (child_frame_id) are taken from the writer that first
// gave one, for as long as that writer stays matched; another writer's transforms of the frame
// meanwhile are refused, counted as "foreign_writer_samples" and reported, so that without DDS
// Security a stranger on the domain cannot move the robot's frames (a restarted publisher, once
// its old writer is gone, takes over).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "afford/common/tf_buffer.hpp"

namespace afford::dds {

class Node;

class TfListener {
 public:
  // Subscribes /tf and /tf_static on the node's participant when params.use_tf. Throws
  // InvalidInput for a negative tolerance or a non-positive cache.
  TfListener(Node& node, const tf::TfParams& params);
  ~TfListener();
  TfListener(const TfListener&) = delete;
  TfListener& operator=(const TfListener&) = delete;

  // X_target_source at the stamp (0: the newest), or nothing. When /tf has given transforms but
  // not this one, the reason is counted under "tf_lookup_failures" and reported, at most once a
  // second per pair of frames, with `purpose` ("camera pose of /afford/camera/points; using
  // /afford/camera/pose").
  std::optional<geometry::Pose3> lookup(const std::string& target, const std::string& source,
                                        std::int64_t stamp_ns, const std::string& purpose);
  // Whether any transform arrived.
  bool active() const { return buffer_.accepted() > 0; }
  const tf::Buffer& buffer() const { return buffer_; }

 private:
  // Reports message() unless `key` was reported less than a second ago.
  void report(const std::string& key, const std::function<std::string()>& message);
  struct Readers;
  // Whether `writer` may set `child_frame` (the authority rule above); records a new authority.
  bool authority(const std::string& child_frame, bool is_static, const std::array<std::uint8_t, 16>& writer);
  Node& node_;
  tf::TfParams params_;
  tf::Buffer buffer_;
  std::mutex report_mutex_;
  std::map<std::string, std::chrono::steady_clock::time_point> last_report_;
  std::mutex authority_mutex_;
  std::map<std::pair<std::string, bool>, std::array<std::uint8_t, 16>> authorities_;  // (frame, static)
  std::unique_ptr<Readers> readers_;
};

}  // namespace afford::dds
