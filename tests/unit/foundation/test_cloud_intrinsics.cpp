// The camera intrinsics an organized cloud says of its camera: the least-squares fit recovers all
// four, the fast estimate the focal length, and a cloud that shows too little falls back to the
// documented default.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "afford/common/cloud_intrinsics.hpp"
#include "afford/common/error.hpp"

using namespace afford::cloud;
using afford::domain::CameraIntrinsics;

namespace {

// A tilted floor 1.5..3 m away seen by a pinhole camera `k`, with a hole of invalid pixels.
Cloud seen_by(const CameraIntrinsics& k, int w = 640, int h = 480) {
  Cloud c;
  c.points.width = w;
  c.points.height = h;
  c.points.resize(std::size_t(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      auto& p = c.points[std::size_t(v) * w + u];
      const double z = 1.5 + 1.5 * (h - v) / h;
      if (u > 100 && u < 140 && v > 200 && v < 260) {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      p.x = float((u - k.cx) * z / k.fx);
      p.y = float((v - k.cy) * z / k.fy);
      p.z = float(z);
    }
  }
  return c;
}

}  // namespace

TEST(CloudIntrinsics, TheFitRecoversAllFourAndTheEstimateTheFocalLength) {
  const CameraIntrinsics k{570.3, 561.0, 310.2, 245.7};
  const Cloud c = seen_by(k);
  const CameraIntrinsics fit = fit_intrinsics(c);
  // Points are floats (7 significant digits): a pixel's coordinates are recovered to ~1e-4 px.
  EXPECT_NEAR(fit.fx, k.fx, 0.01);
  EXPECT_NEAR(fit.fy, k.fy, 0.01);
  EXPECT_NEAR(fit.cx, k.cx, 0.01);
  EXPECT_NEAR(fit.cy, k.cy, 0.01);
  // z / dx of float neighbours 3-5 mm apart: relative error of a few 1e-5.
  EXPECT_NEAR(estimate_focal_length(c), k.fx, 0.1);
  EXPECT_NEAR(focal_length_of(c), k.fx, 0.1);
  EXPECT_EQ(focal_length_of(c, 600.0), 600.0) << "a configured focal length wins";
}

TEST(CloudIntrinsics, ACloudThatShowsTooLittleFallsBackToTheDefault) {
  Cloud unorganized = seen_by({}, 640, 480);
  unorganized.points.width = 640 * 480;
  unorganized.points.height = 1;
  EXPECT_THROW(fit_intrinsics(unorganized), afford::InvalidInput);
  EXPECT_EQ(estimate_focal_length(unorganized), 0.0);
  EXPECT_EQ(focal_length_of(unorganized), CameraIntrinsics{}.fx);
  EXPECT_EQ(CameraIntrinsics{}.fx, 525.0) << "the documented default: a Kinect v1 at 640x480";

  Cloud empty = seen_by({}, 64, 48);
  for (auto& p : empty.points) p.z = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(fit_intrinsics(empty), afford::InvalidInput);
  EXPECT_EQ(focal_length_of(empty), 525.0);
}
