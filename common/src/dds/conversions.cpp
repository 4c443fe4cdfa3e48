#include "afford/dds/conversions.hpp"

#include <cmath>

#include "afford/common/error.hpp"

namespace afford::dds {

void set_stamp(builtin_interfaces::msg::Time& stamp, std::chrono::system_clock::time_point time) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(time.time_since_epoch()).count();
  stamp.sec(static_cast<std::int32_t>(ns / 1000000000LL));
  stamp.nanosec(static_cast<std::uint32_t>(ns % 1000000000LL));
}

std::chrono::system_clock::time_point to_time_point(const builtin_interfaces::msg::Time& stamp) {
  return std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::seconds(stamp.sec()) + std::chrono::nanoseconds(stamp.nanosec())));
}

void to_msg(const Eigen::Vector3d& v, geometry_msgs::msg::Vector3& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}

void to_msg(const Eigen::Vector3d& v, geometry_msgs::msg::Point& out) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}

Eigen::Vector3d from_msg(const geometry_msgs::msg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d from_msg(const geometry_msgs::msg::Point& p) { return {p.x(), p.y(), p.z()}; }

void to_msg(const geometry::Pose3& pose, geometry_msgs::msg::Pose& out) {
  out.position().x(pose.translation().x());
  out.position().y(pose.translation().y());
  out.position().z(pose.translation().z());
  out.orientation().x(pose.rotation().x());
  out.orientation().y(pose.rotation().y());
  out.orientation().z(pose.rotation().z());
  out.orientation().w(pose.rotation().w());
}

void to_msg(const geometry::Pose3& pose, geometry_msgs::msg::Transform& out) {
  out.translation().x(pose.translation().x());
  out.translation().y(pose.translation().y());
  out.translation().z(pose.translation().z());
  out.rotation().x(pose.rotation().x());
  out.rotation().y(pose.rotation().y());
  out.rotation().z(pose.rotation().z());
  out.rotation().w(pose.rotation().w());
}

geometry::Pose3 from_msg(const geometry_msgs::msg::Pose& pose) {
  const Eigen::Vector3d p(pose.position().x(), pose.position().y(), pose.position().z());
  const Eigen::Quaterniond q(pose.orientation().w(), pose.orientation().x(), pose.orientation().y(),
                             pose.orientation().z());
  if (!p.allFinite() || !q.coeffs().allFinite()) {
    throw InvalidInput("Pose has non-finite values: position (" + std::to_string(p.x()) + ", " +
                       std::to_string(p.y()) + ", " + std::to_string(p.z()) + ")");
  }
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    throw InvalidInput("Pose orientation is not a unit quaternion: quaternion norm " +
                       std::to_string(q.norm()));
  }
  return geometry::Pose3(q, p);
}

geometry::Pose3 from_msg(const geometry_msgs::msg::Pose& pose, const std::string& field) {
  try {
    return from_msg(pose);
  } catch (const InvalidInput& e) {
    throw InvalidInput(field + ": " + e.what());
  }
}

void to_cloud_message(sensor_msgs::msg::PointCloud2& m, cloud::CloudMessage& out) {
  out.stamp_sec = m.header().stamp().sec();
  out.stamp_nanosec = m.header().stamp().nanosec();
  out.frame_id = m.header().frame_id();
  out.height = m.height();
  out.width = m.width();
  out.fields.resize(m.fields().size());
  for (std::size_t i = 0; i < m.fields().size(); ++i) {
    const auto& f = m.fields()[i];
    out.fields[i] = {f.name(), f.offset(), f.datatype(), f.count()};
  }
  out.is_bigendian = m.is_bigendian();
  out.point_step = m.point_step();
  out.row_step = m.row_step();
  out.data.swap(m.data());
  m.data().clear();
  out.is_dense = m.is_dense();
}

namespace {
// Everything but the data.
void copy_layout(const cloud::CloudMessage& in, sensor_msgs::msg::PointCloud2& out) {
  out.header().stamp().sec(in.stamp_sec);
  out.header().stamp().nanosec(in.stamp_nanosec);
  out.header().frame_id(in.frame_id);
  out.height(in.height);
  out.width(in.width);
  out.fields().resize(in.fields.size());
  for (std::size_t i = 0; i < in.fields.size(); ++i) {
    out.fields()[i].name(in.fields[i].name);
    out.fields()[i].offset(in.fields[i].offset);
    out.fields()[i].datatype(in.fields[i].datatype);
    out.fields()[i].count(in.fields[i].count);
  }
  out.is_bigendian(in.is_bigendian);
  out.point_step(in.point_step);
  out.row_step(in.row_step);
  out.is_dense(in.is_dense);
}
}  // namespace

void to_msg(const cloud::CloudMessage& in, sensor_msgs::msg::PointCloud2& out) {
  copy_layout(in, out);
  out.data().assign(in.data.begin(), in.data.end());
}

void move_to_msg(cloud::CloudMessage& in, sensor_msgs::msg::PointCloud2& out) {
  copy_layout(in, out);
  out.data().swap(in.data);
}

}  // namespace afford::dds
