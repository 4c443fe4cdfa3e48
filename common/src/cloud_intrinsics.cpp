#include "afford/common/cloud_intrinsics.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "afford/common/error.hpp"

namespace afford::cloud {
namespace {

bool finite(const pcl::PointXYZRGBA& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// f and c of pixel = f a + c by least squares over the sums s = {n, sum a, sum a^2, sum pixel,
// sum a * pixel}; false when the points do not spread enough to tell.
bool solve(const double* s, double& f, double& c) {
  const double det = s[0] * s[2] - s[1] * s[1];
  if (s[0] < 100 || std::abs(det) < 1e-12 * s[0] * s[0]) return false;
  f = (s[0] * s[4] - s[1] * s[3]) / det;
  c = (s[3] - f * s[1]) / s[0];
  return std::isfinite(f) && f > 0;
}

}  // namespace

domain::CameraIntrinsics fit_intrinsics(const Cloud& c) {
  const int w = int(c.points.width), h = int(c.points.height);
  if (h <= 1) throw InvalidInput(fmt::format("the cloud is not organized (height {}): cannot project", h));
  double su[5] = {0}, sv[5] = {0};
  for (int v = 0; v < h; v += 2) {
    for (int u = 0; u < w; u += 2) {
      const auto& p = c.points[std::size_t(v) * w + u];
      if (!std::isfinite(p.z) || p.z <= 0) continue;
      const double a = p.x / p.z, b = p.y / p.z;
      su[0] += 1, su[1] += a, su[2] += a * a, su[3] += u, su[4] += a * u;
      sv[0] += 1, sv[1] += b, sv[2] += b * b, sv[3] += v, sv[4] += b * v;
    }
  }
  domain::CameraIntrinsics k;
  if (!solve(su, k.fx, k.cx) || !solve(sv, k.fy, k.cy)) {
    throw InvalidInput("too few valid points spread over the image to fit the camera's intrinsics");
  }
  return k;
}

double estimate_focal_length(const Cloud& cloud) {
  const auto& pts = cloud.points;
  if (pts.height <= 1) return 0.0;
  // z / dx of horizontal neighbours at one depth, on every 3rd pixel of rows spaced so that at
  // most kMax are looked at (every 8th row of a VGA frame would be 12.8 k), in a buffer on the
  // stack: a frame allocates nothing here.
  constexpr std::size_t kMax = 4096;
  double f[kMax];
  std::size_t count = 0;
  const std::size_t per_row = std::max<std::size_t>(1, pts.width / 3);
  const std::uint32_t row_step =
      std::uint32_t(std::max<std::size_t>(8, (std::size_t(pts.height) * per_row + kMax - 1) / kMax));
  for (std::uint32_t v = 0; v < pts.height; v += row_step) {
    for (std::uint32_t u = 0; u + 1 < pts.width && count < kMax; u += 3) {
      const auto& a = pts[std::size_t(v) * pts.width + u];
      const auto& b = pts[std::size_t(v) * pts.width + u + 1];
      if (!finite(a) || !finite(b) || a.z != b.z || a.z <= 0.0f) continue;
      const double dx = std::abs(double(b.x) - double(a.x));
      if (dx > 1e-7) f[count++] = double(a.z) / dx;
    }
  }
  if (count < 20) return 0.0;
  std::nth_element(f, f + count / 2, f + count);
  return f[count / 2];
}

double focal_length_of(const Cloud& cloud, double configured) {
  if (configured > 0.0) return configured;
  const double estimate = estimate_focal_length(cloud);
  return estimate > 0.0 ? estimate : domain::CameraIntrinsics{}.fx;
}

}  // namespace afford::cloud
