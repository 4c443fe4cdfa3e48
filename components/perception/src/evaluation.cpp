#include "afford/perception/evaluation.hpp"

#include <cmath>

#include "afford/common/error.hpp"
#include "afford/perception/plane_segmentation.hpp"

namespace afford::perception {

FrameScore score_frame(const cloud::Cloud& cloud, const std::vector<std::uint32_t>& truth,
                       const std::vector<DetectedPrimitive>& detected, std::uint32_t table,
                       const EvaluationParams& params) {
  if (truth.size() != cloud.points.size()) {
    throw InvalidInput("score_frame: " + std::to_string(truth.size()) + " labels for " +
                       std::to_string(cloud.points.size()) + " points");
  }
  FrameScore score;
  std::map<std::uint32_t, std::size_t> region_size;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] != 0 && std::isfinite(cloud.points[i].z)) region_size[truth[i]]++;
  }
  std::map<std::uint32_t, std::size_t> covered;
  for (const auto& primitive : detected) {
    std::map<std::uint32_t, std::size_t> votes;
    for (auto i : primitive.pixels) votes[truth.at(i)]++;
    std::uint32_t majority = 0;
    std::size_t majority_count = 0;
    for (const auto& [region, count] : votes) {
      if (count > majority_count) {
        majority = region;
        majority_count = count;
      }
    }
    if (primitive.pixels.size() >= params.min_primitive_points) {
      score.purities.push_back(double(majority_count) / double(primitive.pixels.size()));
      score.scored_pixels += primitive.pixels.size();
      score.majority_pixels += majority_count;
    }
    if (majority != 0) covered[majority] += majority_count;
  }
  for (const auto& [region, size] : region_size) {
    if (size < params.min_region_points) continue;
    score.coverage[region] = double(covered.count(region) ? covered[region] : 0) / double(size);
  }
  if (table != 0 && region_size.count(table) && region_size[table] >= 3) {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const auto& p = cloud.points[i];
      if (truth[i] == table && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
    }
    const Eigen::Vector3d reference = fit_plane(points).normal;
    // The largest plane whose majority is the table.
    const DetectedPrimitive* best = nullptr;
    for (const auto& primitive : detected) {
      if (primitive.type != DetectedPrimitive::Type::Plane) continue;
      std::size_t on_table = 0;
      for (auto i : primitive.pixels) on_table += truth[i] == table;
      if (2 * on_table <= primitive.pixels.size()) continue;
      if (best == nullptr || primitive.pixels.size() > best->pixels.size()) best = &primitive;
    }
    if (best != nullptr) {
      const double c = std::min(1.0, std::abs(best->normal.normalized().dot(reference)));
      score.table_normal_error_deg = std::acos(c) * 180.0 / M_PI;
      score.table_found = *score.table_normal_error_deg < params.table_found_deg;
    }
  }
  return score;
}

std::vector<std::uint32_t> mosd_regions(const cloud::Cloud& cloud) {
  const cloud::ExtraChannel* label = cloud.find_extra("label");
  if (label == nullptr) throw InvalidInput("mOSD frame has no 'label' field");
  std::vector<std::uint32_t> regions(cloud.points.size(), 0);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto l = static_cast<std::uint32_t>(label->values[i]);
    regions[i] = l == 0 ? 0 : (l < 10 ? 1 : l / 10);
  }
  return regions;
}

}  // namespace afford::perception
