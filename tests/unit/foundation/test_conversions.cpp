// Round trips of every IDL <-> domain conversion in afford/dds/conversions.hpp.
#include <gtest/gtest.h>

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

using namespace afford;

TEST(Conversions, StampRoundTripKeepsNanoseconds) {
  const auto t = std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::seconds(1765680000) + std::chrono::nanoseconds(123456789)));
  builtin_interfaces::msg::Time stamp;
  afford::dds::set_stamp(stamp, t);
  EXPECT_EQ(stamp.sec(), 1765680000);
  EXPECT_EQ(stamp.nanosec(), 123456789u);
  EXPECT_EQ(afford::dds::to_time_point(stamp), t);
}

TEST(Conversions, PoseRoundTripAndRejection) {
  const geometry::Pose3 x(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                          Eigen::Vector3d(0.5, -1.25, 2.0));
  geometry_msgs::msg::Pose m;
  afford::dds::to_msg(x, m);
  EXPECT_TRUE(afford::dds::from_msg(m).is_approx(x, 1e-12));
  // A slightly denormalized quaternion (as ROS tools write them) is normalized ...
  m.orientation().w(m.orientation().w() * (1.0 + 5e-4));
  EXPECT_TRUE(afford::dds::from_msg(m).is_valid());
  // ... an invalid one, or NaN, is refused with the values.
  m.orientation().w(2.0);
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
  afford::dds::to_msg(x, m);
  m.position().y(std::nan(""));
  EXPECT_THROW(afford::dds::from_msg(m), InvalidInput);
}

namespace {
cloud::CloudMessage sample_cloud() {
  cloud::CloudMessage c;
  c.stamp_sec = 12;
  c.stamp_nanosec = 34;
  c.frame_id = "camera_optical";
  c.height = 2;
  c.width = 3;
  c.fields = {{"x", 0, 7, 1}, {"y", 4, 7, 1}, {"z", 8, 7, 1}, {"label", 12, 6, 1}};
  c.point_step = 16;
  c.row_step = 48;
  c.data.resize(96);
  for (std::size_t i = 0; i < c.data.size(); ++i) c.data[i] = std::uint8_t(i * 7);
  c.is_dense = true;
  return c;
}

void expect_same(const cloud::CloudMessage& a, const cloud::CloudMessage& b) {
  EXPECT_EQ(a.stamp_sec, b.stamp_sec);
  EXPECT_EQ(a.stamp_nanosec, b.stamp_nanosec);
  EXPECT_EQ(a.frame_id, b.frame_id);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.width, b.width);
  ASSERT_EQ(a.fields.size(), b.fields.size());
  for (std::size_t i = 0; i < a.fields.size(); ++i) {
    EXPECT_EQ(a.fields[i].name, b.fields[i].name);
    EXPECT_EQ(a.fields[i].offset, b.fields[i].offset);
    EXPECT_EQ(a.fields[i].datatype, b.fields[i].datatype);
    EXPECT_EQ(a.fields[i].count, b.fields[i].count);
  }
  EXPECT_EQ(a.point_step, b.point_step);
  EXPECT_EQ(a.row_step, b.row_step);
  EXPECT_EQ(a.data, b.data);
  EXPECT_EQ(a.is_dense, b.is_dense);
}
}  // namespace

TEST(Conversions, PointCloud2CopyAndMoveRoundTrips) {
  const cloud::CloudMessage original = sample_cloud();
  sensor_msgs::msg::PointCloud2 m;
  afford::dds::to_msg(original, m);
  cloud::CloudMessage back;
  afford::dds::to_cloud_message(m, back);  // moves the data out of m
  expect_same(back, original);
  EXPECT_TRUE(m.data().empty());

  // move_to_msg: same message, and the caller's buffer comes back as the message's old one.
  sensor_msgs::msg::PointCloud2 reused;
  reused.data().assign(500, 1);
  const auto* old_buffer = reused.data().data();
  cloud::CloudMessage moving = sample_cloud();
  afford::dds::move_to_msg(moving, reused);
  EXPECT_EQ(moving.data.data(), old_buffer);
  cloud::CloudMessage again;
  afford::dds::to_cloud_message(reused, again);
  expect_same(again, original);
}

TEST(Conversions, PoseToTransformKeepsEveryComponent) {
  const afford::geometry::Pose3 X(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                                  Eigen::Vector3d(0.1, -2.5, 3e3));
  geometry_msgs::msg::Transform t;
  afford::dds::to_msg(X, t);
  const afford::geometry::Pose3 back(Eigen::Quaterniond(t.rotation().w(), t.rotation().x(), t.rotation().y(), t.rotation().z()),
                                     Eigen::Vector3d(t.translation().x(), t.translation().y(), t.translation().z()));
  EXPECT_TRUE(back.is_approx(X, 1e-15));
}
