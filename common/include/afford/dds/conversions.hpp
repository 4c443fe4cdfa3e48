// IDL <-> domain conversions for the ROS 2 interfaces every component shares. Each has a
// round-trip test in tests/unit/foundation/test_conversions.cpp.
#pragma once

#include <chrono>
#include <string>

#include "afford/common/cloud_message.hpp"
#include "afford/common/geometry.hpp"
#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/Pose.h"
#include "geometry_msgs/msg/Transform.h"
#include "sensor_msgs/msg/PointCloud2.h"

namespace afford::dds {

void set_stamp(builtin_interfaces::msg::Time& stamp, std::chrono::system_clock::time_point time);
std::chrono::system_clock::time_point to_time_point(const builtin_interfaces::msg::Time& stamp);

void to_msg(const Eigen::Vector3d& v, geometry_msgs::msg::Vector3& out);
void to_msg(const Eigen::Vector3d& v, geometry_msgs::msg::Point& out);
// Unchecked: the callers test finiteness where their field needs it.
Eigen::Vector3d from_msg(const geometry_msgs::msg::Vector3& v);
Eigen::Vector3d from_msg(const geometry_msgs::msg::Point& p);

void to_msg(const geometry::Pose3& pose, geometry_msgs::msg::Pose& out);
void to_msg(const geometry::Pose3& pose, geometry_msgs::msg::Transform& out);
// Throws InvalidInput for non-finite values or a quaternion far from unit norm (> 1e-3);
// a nearly-unit quaternion is normalized.
geometry::Pose3 from_msg(const geometry_msgs::msg::Pose& pose);
// The same, its error prefixed with `field` (e.g. "hypothesis 7: end_effector_poses[1]").
geometry::Pose3 from_msg(const geometry_msgs::msg::Pose& pose, const std::string& field);

// Moves the message's data buffer (no copy of the points); `message` is left without data.
void to_cloud_message(sensor_msgs::msg::PointCloud2& message, cloud::CloudMessage& out);
// Copies `in` into `out`, reusing out's buffers.
void to_msg(const cloud::CloudMessage& in, sensor_msgs::msg::PointCloud2& out);
// The same without copying the points: the data buffers are swapped, so `in` is left holding
// out's previous buffer (a publisher that refills `in` every frame then allocates nothing).
void move_to_msg(cloud::CloudMessage& in, sensor_msgs::msg::PointCloud2& out);

}  // namespace afford::dds
