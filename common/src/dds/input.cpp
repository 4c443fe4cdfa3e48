#include "afford/dds/input.hpp"

#include <algorithm>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/ports.hpp"

namespace afford::dds {

void reject_input(Node& node, const std::string& topic, const std::string& why, const std::string& instead,
                  const std::string& counter) {
  node.count(counter);
  node.report_error(topic + ": " + why + "; " + instead);
}

std::optional<geometry::Pose3> decode_pose(Node& node, const geometry_msgs::msg::Pose& pose,
                                           const std::string& topic, const std::string& instead) {
  try {
    return from_msg(pose);
  } catch (const InvalidInput& e) {
    reject_input(node, topic, e.what(), instead);
    return std::nullopt;
  }
}

bool in_world_frame(Node& node, const std::string& frame_id, const std::string& world_frame,
                    const std::string& topic, const std::string& counter, const std::string& instead) {
  if (frame_id.empty() || frame_id == world_frame) return true;
  reject_input(node, topic,
               "frame_id '" + printable(frame_id, 64) + "' is not the world frame '" + world_frame + "'",
               instead, counter);
  return false;
}

bool StateOwner::admit(Node& node, const std::string& topic, const Handle& writer,
                       const std::function<bool(const Handle&)>& matched) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!owner_ || *owner_ == writer || !matched(*owner_)) {
    if (owner_ && *owner_ != writer) node.log().info("{}: its writer is gone; taking the next one's", topic);
    owner_ = writer;
    reported_.clear();
    return true;
  }
  node.count("foreign_writer_samples");
  if (std::find(reported_.begin(), reported_.end(), writer) == reported_.end()) {
    reported_.push_back(writer);
    node.report_error(topic +
                      ": a second writer publishes it while the first is alive; its samples are "
                      "ignored (a topic like this has one source: stop the other publisher)");
  }
  return false;
}

std::function<void(geometry_msgs::msg::PoseStamped&, const eprosima::fastdds::dds::SampleInfo&)>
store_base_pose(Node& node, std::mutex& mutex, geometry::Pose3& X_WB, StateOwner* owner,
                std::function<bool(const StateOwner::Handle&)> matched) {
  return [&node, &mutex, &X_WB, owner, matched](geometry_msgs::msg::PoseStamped& m,
                                                const eprosima::fastdds::dds::SampleInfo& info) {
    const auto pose =
        decode_pose(node, m.pose(), ports::kBasePose.topic, "pose ignored, keeping the last one");
    if (!pose) return;
    if (owner != nullptr && !owner->admit(node, ports::kBasePose.topic, info.publication_handle, matched))
      return;
    std::lock_guard<std::mutex> lock(mutex);
    X_WB = *pose;
  };
}

}  // namespace afford::dds
