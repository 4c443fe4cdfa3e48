#include "afford/perception/occupancy.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <sstream>

#include "afford/common/error.hpp"

namespace afford::perception {

struct OccupancyMap::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
};

OccupancyMap::OccupancyMap(const OccupancyParams& params) : params_(params) {
  require_input(
      params_.resolution > 0.0 && std::isfinite(params_.resolution),
      "occupancy: resolution must be a positive number of metres, got " + std::to_string(params_.resolution));
  require_input(params_.pixel_stride >= 1, "occupancy: pixel_stride must be >= 1");
  impl_ = std::make_unique<Impl>(params_.resolution);
}
OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

std::size_t OccupancyMap::insert(const cloud::Cloud& cloud, const geometry::Pose3& X_WC) {
  if (!params_.accumulate) clear();
  const auto& pts = cloud.points;
  const std::uint32_t stride = std::uint32_t(params_.pixel_stride);
  const std::uint32_t rows = pts.height, cols = pts.width;
  octomap::Pointcloud scan;
  scan.reserve(std::size_t(rows / stride + 1) * (cols / stride + 1));
  const Eigen::Matrix3d R = X_WC.rotation_matrix();
  const Eigen::Vector3d t = X_WC.translation();
  for (std::uint32_t v = 0; v < rows; v += pts.isOrganized() ? stride : 1) {
    for (std::uint32_t u = 0; u < cols; u += stride) {
      const auto& p = pts[std::size_t(v) * cols + u];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const Eigen::Vector3d w = R * Eigen::Vector3d(p.x, p.y, p.z) + t;
      scan.push_back(float(w.x()), float(w.y()), float(w.z()));
    }
  }
  if (scan.size() == 0) return 0;
  // discretize: one ray per end cell, the usual speed-up for dense clouds.
  impl_->tree.insertPointCloud(scan, octomap::point3d(float(t.x()), float(t.y()), float(t.z())),
                               params_.max_range, false, true);
  return scan.size();
}

void OccupancyMap::clear() { impl_->tree.clear(); }

Occupancy OccupancyMap::query(const Eigen::Vector3d& p_W) const {
  const octomap::OcTreeNode* node = impl_->tree.search(p_W.x(), p_W.y(), p_W.z());
  if (node == nullptr) return Occupancy::Unknown;
  return impl_->tree.isNodeOccupied(node) ? Occupancy::Occupied : Occupancy::Free;
}

std::size_t OccupancyMap::occupied_leaves() const {
  std::size_t n = 0;
  for (auto it = impl_->tree.begin_leafs(), end = impl_->tree.end_leafs(); it != end; ++it) {
    n += impl_->tree.isNodeOccupied(*it);
  }
  return n;
}

std::size_t OccupancyMap::free_leaves() const {
  std::size_t n = 0;
  for (auto it = impl_->tree.begin_leafs(), end = impl_->tree.end_leafs(); it != end; ++it) {
    n += !impl_->tree.isNodeOccupied(*it);
  }
  return n;
}

double OccupancyMap::resolution() const { return impl_->tree.getResolution(); }

std::vector<std::int8_t> OccupancyMap::serialize() const {
  std::stringstream stream;
  impl_->tree.writeBinaryData(stream);
  const std::string bytes = stream.str();
  return std::vector<std::int8_t>(bytes.begin(), bytes.end());
}

OccupancyMap OccupancyMap::deserialize(const std::string& id, double resolution,
                                       const std::vector<std::int8_t>& data) {
  if (id != tree_type()) {
    throw InvalidInput("octomap: id '" + id + "' is not supported (expected '" + std::string(tree_type()) +
                       "')");
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw InvalidInput("octomap: resolution " + std::to_string(resolution) + " is not a positive number");
  }
  OccupancyParams params;
  params.resolution = resolution;
  OccupancyMap map(params);
  std::stringstream stream(std::string(data.begin(), data.end()));
  map.impl_->tree.readBinaryData(stream);
  // readBinaryData reads 2 bits per child; a stream that ran out leaves it failed.
  if (!stream || stream.peek() != std::char_traits<char>::eof()) {
    throw InvalidInput("octomap: binary data of " + std::to_string(data.size()) +
                       " bytes is truncated or has trailing bytes");
  }
  return map;
}

}  // namespace afford::perception
