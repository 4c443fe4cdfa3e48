// afford::tf::Buffer: chains composed through the common ancestor, interpolation between stamps,
// static transforms at every time, a bounded history, and refusals and lookup errors that name
// the frame and the staleness at fault.
#include <gtest/gtest.h>

#include <cmath>

#include "afford/common/tf_buffer.hpp"

namespace {

using afford::geometry::Pose3;
using afford::tf::Buffer;
using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr std::int64_t kSecond = 1000000000LL;

Quaterniond yaw(double a) { return Quaterniond(Eigen::AngleAxisd(a, Vector3d::UnitZ())); }

TEST(TfBuffer, ComposesChainsThroughTheCommonAncestor) {
  Buffer tf;
  // map -> odom -> base_footprint -> pelvis -> head -> camera, and pelvis -> hand.
  ASSERT_EQ(tf.set("map", "odom", yaw(0.3), Vector3d(1, 2, 0), 0, true), "");
  ASSERT_EQ(tf.set("odom", "base_footprint", yaw(-0.5), Vector3d(0.5, 0, 0), 5 * kSecond, false), "");
  ASSERT_EQ(tf.set("base_footprint", "pelvis", Quaterniond::Identity(), Vector3d(0, 0, 0.9), 0, true), "");
  ASSERT_EQ(tf.set("pelvis", "head", yaw(0.2), Vector3d(0, 0, 0.6), 5 * kSecond, false), "");
  ASSERT_EQ(tf.set("/head", "camera", Quaterniond(0.5, -0.5, 0.5, -0.5), Vector3d(0.1, 0, 0.05), 0, true),
            "");
  ASSERT_EQ(tf.set("pelvis", "hand", yaw(1.0), Vector3d(0.3, -0.2, 0.1), 5 * kSecond, false), "");
  const Pose3 X_map_odom(yaw(0.3), Vector3d(1, 2, 0)), X_odom_b(yaw(-0.5), Vector3d(0.5, 0, 0)),
      X_b_p(Quaterniond::Identity(), Vector3d(0, 0, 0.9)), X_p_h(yaw(0.2), Vector3d(0, 0, 0.6)),
      X_h_c(Quaterniond(0.5, -0.5, 0.5, -0.5), Vector3d(0.1, 0, 0.05)),
      X_p_hand(yaw(1.0), Vector3d(0.3, -0.2, 0.1));

  const auto up = tf.lookup("map", "camera", 5 * kSecond);
  ASSERT_TRUE(up) << up.error;
  EXPECT_TRUE(up.transform.is_approx(X_map_odom * X_odom_b * X_b_p * X_p_h * X_h_c, 1e-12));
  const auto down = tf.lookup("camera", "map", 5 * kSecond);
  ASSERT_TRUE(down) << down.error;
  EXPECT_TRUE(down.transform.is_approx((X_map_odom * X_odom_b * X_b_p * X_p_h * X_h_c).inverse(), 1e-12));
  // Across a branch: the hand in the camera frame goes up to pelvis and down again.
  const auto across = tf.lookup("camera", "/hand", 5 * kSecond);
  ASSERT_TRUE(across) << across.error;
  EXPECT_TRUE(across.transform.is_approx((X_p_h * X_h_c).inverse() * X_p_hand, 1e-12));
  const auto same = tf.lookup("camera", "camera", 123);
  ASSERT_TRUE(same);
  EXPECT_TRUE(same.transform.is_approx(Pose3(), 0.0));
}

TEST(TfBuffer, InterpolatesBetweenStampsAndTimeZeroIsTheNewestCommonTime) {
  Buffer tf;
  ASSERT_EQ(tf.set("odom", "base", yaw(0.0), Vector3d(0, 0, 0), 10 * kSecond, false), "");
  ASSERT_EQ(tf.set("odom", "base", yaw(1.0), Vector3d(2, 0, 0), 12 * kSecond, false), "");
  ASSERT_EQ(tf.set("base", "arm", yaw(0.0), Vector3d(1, 0, 0), 11 * kSecond, false), "");
  // A quarter of the way: translation linear, rotation by slerp (a quarter of the angle).
  const auto q = tf.lookup("odom", "base", 10 * kSecond + kSecond / 2);
  ASSERT_TRUE(q) << q.error;
  EXPECT_NEAR(q.transform.translation().x(), 0.5, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(q.transform.rotation()).angle(), 0.25, 1e-12);
  // Time 0: the newest time both moving links cover is the arm's 11 s.
  const auto latest = tf.lookup("odom", "arm", 0);
  ASSERT_TRUE(latest) << latest.error;
  EXPECT_EQ(latest.stamp_ns, 11 * kSecond);
  EXPECT_TRUE(latest.transform.is_approx(
      Pose3(yaw(0.5), Vector3d(1, 0, 0)) * Pose3(yaw(0), Vector3d(1, 0, 0)), 1e-12));
}

TEST(TfBuffer, StaleAndTooOldLookupsNameTheLinkAndTheAge) {
  Buffer tf;
  ASSERT_EQ(tf.set("world", "base_footprint", yaw(0), Vector3d(0, 0, 0), 20 * kSecond, false), "");
  ASSERT_EQ(tf.set("world", "base_footprint", yaw(0), Vector3d(0.1, 0, 0), 21 * kSecond, false), "");
  // 0.5 s past the newest: refused without tolerance, the newest one with 0.6 s of tolerance.
  const auto stale = tf.lookup("world", "base_footprint", 21 * kSecond + kSecond / 2);
  ASSERT_FALSE(stale);
  EXPECT_NE(stale.error.find("'world' -> 'base_footprint' is stale"), std::string::npos) << stale.error;
  EXPECT_NE(stale.error.find("0.500 s older"), std::string::npos) << stale.error;
  const auto held = tf.lookup("world", "base_footprint", 21 * kSecond + kSecond / 2, 0.6);
  ASSERT_TRUE(held) << held.error;
  EXPECT_NEAR(held.transform.translation().x(), 0.1, 1e-12);
  const auto old = tf.lookup("world", "base_footprint", 19 * kSecond);
  ASSERT_FALSE(old);
  EXPECT_NE(old.error.find("no transform that old"), std::string::npos) << old.error;
  const auto missing = tf.lookup("world", "camera_optical", 0);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error.find("frame 'camera_optical' is unknown"), std::string::npos) << missing.error;
  EXPECT_NE(missing.error.find("base_footprint"), std::string::npos)
      << "the known frames are listed: " << missing.error;
  ASSERT_EQ(tf.set("map", "odom", yaw(0), Vector3d(0, 0, 0), 0, true), "");
  const auto apart = tf.lookup("map", "base_footprint", 0);
  ASSERT_FALSE(apart);
  EXPECT_NE(apart.error.find("not connected"), std::string::npos) << apart.error;
  EXPECT_NE(apart.error.find("'world'"), std::string::npos) << apart.error;
}

TEST(TfBuffer, RefusesBadTransformsAndCountsThem) {
  Buffer tf;
  const double nan = std::nan("");
  EXPECT_NE(tf.set("a", "b", yaw(0), Vector3d(nan, 0, 0), kSecond, false).find("not finite"),
            std::string::npos);
  EXPECT_NE(
      tf.set("a", "b", Quaterniond(0.5, 0, 0, 0), Vector3d::Zero(), kSecond, false).find("not normalized"),
      std::string::npos);
  EXPECT_NE(tf.set("a", "a", yaw(0), Vector3d::Zero(), kSecond, false).find("own parent"), std::string::npos);
  EXPECT_NE(tf.set("", "a", yaw(0), Vector3d::Zero(), kSecond, false).find("empty"), std::string::npos);
  // Within tf2's tolerance the quaternion is normalized and accepted.
  EXPECT_EQ(tf.set("a", "b", Quaterniond(1.004, 0, 0, 0), Vector3d::Zero(), kSecond, false), "");
  EXPECT_EQ(tf.set("b", "c", yaw(0), Vector3d::Zero(), kSecond, false), "");
  const std::string loop = tf.set("c", "a", yaw(0), Vector3d::Zero(), kSecond, false);
  EXPECT_NE(loop.find("close a loop"), std::string::npos) << loop;
  EXPECT_EQ(tf.refused(), 5u);
  EXPECT_EQ(tf.accepted(), 2u);
  const auto ok = tf.lookup("a", "c", kSecond);
  ASSERT_TRUE(ok) << ok.error;
  EXPECT_TRUE(ok.transform.rotation().isApprox(Quaterniond::Identity(), 1e-12));
}

TEST(TfBuffer, HistoryIsBoundedByAgeAndCount) {
  afford::tf::BufferParams params;
  params.cache_seconds = 2.0;
  params.max_per_frame = 1000;
  Buffer tf(params);
  for (int i = 0; i <= 100; ++i) {
    ASSERT_EQ(tf.set("odom", "base", yaw(0), Vector3d(0.01 * i, 0, 0), i * kSecond / 10, false), "");
  }
  // Stamps 0..10 s every 0.1 s with 2 s kept: 8 s is the oldest still there.
  EXPECT_FALSE(tf.lookup("odom", "base", 7 * kSecond + kSecond / 2));
  const auto kept = tf.lookup("odom", "base", 8 * kSecond + kSecond / 20);
  ASSERT_TRUE(kept) << kept.error;
  EXPECT_NEAR(kept.transform.translation().x(), 0.805, 1e-9);
  // A sample from before the history is refused, not inserted.
  EXPECT_NE(
      tf.set("odom", "base", yaw(0), Vector3d::Zero(), 7 * kSecond, false).find("older than the history"),
      std::string::npos);
  params.max_per_frame = 10;
  Buffer small(params);
  for (int i = 0; i < 50; ++i) small.set("odom", "base", yaw(0), Vector3d::Zero(), i * kSecond / 100, false);
  EXPECT_FALSE(small.lookup("odom", "base", 39 * kSecond / 100));
  EXPECT_TRUE(small.lookup("odom", "base", 40 * kSecond / 100));
}

TEST(TfBuffer, ANewParentStartsANewHistory) {
  Buffer tf;
  ASSERT_EQ(tf.set("odom", "base", yaw(0), Vector3d(1, 0, 0), kSecond, false), "");
  ASSERT_EQ(tf.set("map", "base", yaw(0), Vector3d(2, 0, 0), 2 * kSecond, false), "");
  EXPECT_FALSE(tf.lookup("odom", "base", kSecond)) << "base no longer hangs from odom";
  const auto now = tf.lookup("map", "base", 2 * kSecond);
  ASSERT_TRUE(now) << now.error;
  EXPECT_NEAR(now.transform.translation().x(), 2.0, 1e-12);
}

}  // namespace
