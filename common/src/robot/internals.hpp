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
  // Link i's joint: the pose of the joint frame in the parent link, X_PJ, and the unit axis in
  // the joint frame. The same numbers as the KDL segment (f_tip = X_PJ, axis X_PJ.M * axis), kept
  // apart because KDL::Joint::pose caches its last angle in mutable members: sharing segments
  // between threads races (found as maps that changed with the thread count).
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> X_PJ;
  std::vector<Eigen::Vector3d> axis;
  // geometry[i][k]: FCL geometry of links()[i].shapes[k].
  std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>> geometry;
};

}  // namespace afford::robot
