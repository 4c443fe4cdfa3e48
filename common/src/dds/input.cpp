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

}  // namespace afford::dds
