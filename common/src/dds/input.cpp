#include "afford/dds/input.hpp"

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::dds {

std::optional<geometry::Pose3> decode_pose(Node& node, const geometry_msgs::msg::Pose& pose, const std::string& topic,
                                           const std::string& instead) {
  try {
    return from_msg(pose);
  } catch (const InvalidInput& e) {
    node.count("bad_inputs");
    node.report_error(topic + ": " + e.what() + "; " + instead);
    return std::nullopt;
  }
}

std::function<void(geometry_msgs::msg::PoseStamped&, const eprosima::fastdds::dds::SampleInfo&)> store_base_pose(
    Node& node, std::mutex& mutex, geometry::Pose3& X_WB) {
  return [&node, &mutex, &X_WB](geometry_msgs::msg::PoseStamped& m, const eprosima::fastdds::dds::SampleInfo&) {
    const auto pose = decode_pose(node, m.pose(), "/afford/robot/base_pose", "pose ignored, keeping the last one");
    if (!pose) return;
    std::lock_guard<std::mutex> lock(mutex);
    X_WB = *pose;
  };
}

}  // namespace afford::dds
