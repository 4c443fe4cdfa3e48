#include "afford/perception/perception_messages.hpp"

namespace afford::perception {

void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out) {
  out.binary(true);
  out.id(OccupancyMap::tree_type());
  out.resolution(in.resolution());
  out.data(in.serialize());
}

}  // namespace afford::perception
