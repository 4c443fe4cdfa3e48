// Decoding inputs in node callbacks the same way everywhere (DESIGN.md style rule 4): a bad
// sample is counted as `bad_inputs`, named in ComponentStatus' last_error with what the node does
// instead, and the node keeps running.
#pragma once

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/error.hpp"
#include "afford/common/geometry.hpp"
#include "afford/dds/node.hpp"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/PoseStamped.h"

namespace afford::dds {

// What a node does with an input it cannot use: counts `counter` ("bad_inputs", or
// "frames_rejected" for a whole frame) and names "<topic>: <why>; <instead>" in last_error.
void reject_input(Node& node, const std::string& topic, const std::string& why, const std::string& instead,
                  const std::string& counter = "bad_inputs");

// The pose, or nullopt after counting and reporting "<topic>: <why>; <instead>".
std::optional<geometry::Pose3> decode_pose(Node& node, const geometry_msgs::msg::Pose& pose,
                                           const std::string& topic, const std::string& instead);

// Whether a message in frame `frame_id` is in the world frame (an empty frame_id says it is); if
// not, counts `counter` ("bad_inputs", or "frames_rejected" for a whole frame), names the topic,
// the frame (quoted short: a peer's frame_id may be megabytes) and the world frame in last_error
// as "<topic>: frame_id '<frame>' is not the world frame '<world>'; <instead>", and returns false.
bool in_world_frame(Node& node, const std::string& frame_id, const std::string& world_frame,
                    const std::string& topic, const std::string& counter, const std::string& instead);

// Each item of a message (its primitives, hypotheses, affordances, ...) given to `use`, which
// decodes and keeps it; an item for which `use` throws InvalidInput is counted as `bad_inputs`
// and named in last_error as "<topic>: <why>; <instead>", and the others are used. `use` must
// keep nothing of an item before the step that may throw. Returns how many were skipped.
template <class Items, class Use>
std::size_t for_each_decoded(Node& node, const std::string& topic, const Items& items, Use&& use,
                             const std::string& instead = "skipped") {
  std::size_t skipped = 0;
  for (const auto& item : items) {
    try {
      use(item);
    } catch (const InvalidInput& e) {
      ++skipped;
      reject_input(node, topic, e.what(), instead);
    }
  }
  return skipped;
}

// Who may move a state topic such as /afford/camera/pose or /afford/robot/base_pose: the writer
// of the first valid sample owns it for as long as it stays matched; samples of any other writer
// meanwhile are refused, counted as `foreign_writer_samples` and reported (once per writer).
// When the owner is gone (its component stopped or restarted), the next writer's sample is taken
// and that writer owns the topic. Without DDS Security anyone on the domain can write a pose; a
// pose written once (transient local) by the camera's driver can then no longer be replaced for
// good by a stranger. Under DDS Security the permissions already grant the topic to one enclave.
class StateOwner {
 public:
  using Handle = eprosima::fastrtps::rtps::InstanceHandle_t;
  // True when a sample of `writer` may be used; `matched(h)` says whether writer h is matched now.
  bool admit(Node& node, const std::string& topic, const Handle& writer,
             const std::function<bool(const Handle&)>& matched);
  // The same for a sample `info` taken by `reader` (a Reader, which knows its matched writers).
  template <class ReaderT>
  bool admit(Node& node, const std::string& topic, const eprosima::fastdds::dds::SampleInfo& info,
             const ReaderT& reader) {
    return admit(node, topic, info.publication_handle,
                 [&reader](const Handle& h) { return reader.writer_matched(h); });
  }

 private:
  std::mutex mutex_;
  std::optional<Handle> owner_;
  std::vector<Handle> reported_;
};

// A /afford/robot/base_pose reader callback: each valid pose replaces `X_WB` under `mutex`; a bad
// one is counted and reported, and the last pose kept. With `owner` and `matched`, only the
// owning writer's poses are taken (StateOwner).
std::function<void(geometry_msgs::msg::PoseStamped&, const eprosima::fastdds::dds::SampleInfo&)>
store_base_pose(Node& node, std::mutex& mutex, geometry::Pose3& X_WB, StateOwner* owner = nullptr,
                std::function<bool(const StateOwner::Handle&)> matched = {});

// A reader callback that appends every sample to `queue` under `mutex` and wakes `ready`: how a
// command topic (reliable, keep all: nothing accepted is lost) feeds a node's worker thread.
template <class Message>
auto enqueue_into(std::mutex& mutex, std::deque<Message>& queue, std::condition_variable& ready) {
  return [&mutex, &queue, &ready](Message& m, const auto&) {
    std::lock_guard<std::mutex> lock(mutex);
    queue.push_back(std::move(m));
    ready.notify_one();
  };
}

}  // namespace afford::dds
