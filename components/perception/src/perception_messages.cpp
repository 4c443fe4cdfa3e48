#include "afford/perception/perception_messages.hpp"

#include "afford/dds/conversions.hpp"

namespace afford::perception {

void to_msg(const SurfacePatchResult& in, afford_msgs::msg::SurfacePatch& out) {
  out.id(in.id);
  dds::to_msg(in.local_curvature_frame, out.local_curvature_frame());
  dds::to_msg(in.centroid, out.centroid());
  dds::to_msg(in.normal, out.normal());
  out.curvature_max(in.kappa_max);
  out.curvature_min(in.kappa_min);
  dds::to_msg(in.direction_max, out.direction_max());
  dds::to_msg(in.direction_min, out.direction_min());
  out.area(in.area);
  out.radius(in.radius);
  out.point_count(in.sample_count);
  out.primitive_id(in.primitive_id);
}

void to_msg(const OccupancyMap& in, octomap_msgs::msg::Octomap& out) {
  out.binary(true);
  out.id(OccupancyMap::tree_type());
  out.resolution(in.resolution());
  out.data(in.serialize());
}

}  // namespace afford::perception
