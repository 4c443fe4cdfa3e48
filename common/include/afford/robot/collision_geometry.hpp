// FCL geometry of a robot collision shape, optionally grown on every side: the robot model's
// self-collision pair selection and the reach planner's padded checks share it. Only files that
// use FCL include this.
#pragma once

#include <memory>

#include "afford/robot/robot_model.hpp"

namespace fcl {
template <typename S>
class CollisionGeometry;
}  // namespace fcl

namespace afford::robot {

// The shape grown by `margin` [m] on every side (a box's sizes by 2 margin, a cylinder's radius by
// margin and length by 2 margin, a sphere's radius by margin), its local AABB computed.
std::shared_ptr<fcl::CollisionGeometry<double>> grown_geometry(const CollisionShape& shape, double margin);

}  // namespace afford::robot
