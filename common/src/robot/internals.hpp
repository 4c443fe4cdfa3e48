// What RobotModel keeps of KDL and FCL; only the robot library's sources include this.
#pragma once

#include <fcl/geometry/collision_geometry.h>
#include <kdl/segment.hpp>
#include <kdl/tree.hpp>

#include <memory>
#include <vector>

#include "afford/robot/robot_model.hpp"

namespace afford::robot {

struct RobotModel::Internals {
  KDL::Tree tree;
  // segments[i]: the KDL segment ending at link i (unused for the root).
  std::vector<KDL::Segment> segments;
  // geometry[i][k]: FCL geometry of links()[i].shapes[k].
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>> geometry;
};

}  // namespace afford::robot
