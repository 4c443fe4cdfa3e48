#include "afford/monitor/snapshot.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "afford/common/error.hpp"
#include "afford/common/point_cloud.hpp"

namespace afford::monitor {

void write_snapshot(const cloud::Cloud& cloud, const std::string& path) {
  const int w = static_cast<int>(cloud.points.width), h = static_cast<int>(cloud.points.height);
  if (h <= 1)
    throw InvalidInput("--snapshot: the last cloud is unorganized (" + std::to_string(w) + " points)");
  float z_min = INFINITY, z_max = -INFINITY;
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.z)) {
      z_min = std::min(z_min, p.z);
      z_max = std::max(z_max, p.z);
    }
  }
  cv::Mat image(h, 2 * w, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat depth(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto& p = cloud.points[std::size_t(v) * w + u];
      if (!std::isfinite(p.z)) continue;
      image.at<cv::Vec3b>(v, u) = cv::Vec3b(p.b, p.g, p.r);
      const float t = z_max > z_min ? (p.z - z_min) / (z_max - z_min) : 0.0f;
      depth.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(255 - 230 * t);
    }
  }
  cv::Mat depth_colour;
  cv::applyColorMap(depth, depth_colour, cv::COLORMAP_INFERNO);
  depth_colour.setTo(cv::Scalar(0, 0, 0), depth == 0);
  depth_colour.copyTo(image(cv::Rect(w, 0, w, h)));
  if (!cv::imwrite(path, image)) throw InvalidInput(path + ": cannot write PNG");
}

}  // namespace afford::monitor
