// Reach-planner inputs the planning tests share: a floor to stand on and a left-hand grasp.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "afford/dds/conversions.hpp"
#include "afford_msgs/msg/PrimitiveArray.h"
#include "afford_msgs/msg/ReachRequest.h"

namespace afford::test {

// The floor: a plane through the world origin, z up, 6 m across.
inline afford_msgs::msg::PrimitiveArray floor_only() {
  afford_msgs::msg::PrimitiveArray a;
  a.header().frame_id("world");
  afford_msgs::msg::Primitive p;
  p.id(1);
  p.type(afford_msgs::msg::Primitive_Constants::PLANE);
  p.parameters({0, 0, 1, 0});
  afford::dds::to_msg(geometry::Pose3(), p.pose());
  p.extents().x(6.0);
  p.extents().y(6.0);
  a.primitives().push_back(p);
  return a;
}

// A G-Pr reach of the left hand to X_WG, its pre-grasp 0.1 m back along the tool's z.
inline afford_msgs::msg::ReachRequest grasp_request(const std::string& id, const Eigen::Isometry3d& X_WG) {
  afford_msgs::msg::ReachRequest r;
  r.header().frame_id("world");
  r.request_id(id);
  r.affordance_label("G-Pr");
  r.targets().emplace_back();
  r.targets().back().end_effector("left_hand");
  afford::dds::to_msg(geometry::Pose3(X_WG.linear(), X_WG.translation()), r.targets().back().grasp());
  const Eigen::Isometry3d X_WP = X_WG * Eigen::Translation3d(0, 0, -0.1);
  afford::dds::to_msg(geometry::Pose3(X_WP.linear(), X_WP.translation()), r.targets().back().pre_grasp());
  return r;
}

}  // namespace afford::test
