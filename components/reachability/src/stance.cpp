#include "afford/reachability/stance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "afford/common/error.hpp"

namespace afford::reachability {

std::string Stance::describe() const {
  const Eigen::Vector3d p = X_WB.translation();
  const Eigen::Vector3d x = X_WB.rotation() * Eigen::Vector3d::UnitX();
  char text[200];
  std::snprintf(text, sizeof(text), "base at (%.2f, %.2f) facing %.0f deg: %zu candidate(s) reachable, stability sum %.2f "
                "(%zu stances scored, %zu blocked)",
                p.x(), p.y(), std::atan2(x.y(), x.x()) * 180.0 / M_PI, reachable, score, evaluated, blocked);
  return text;
}

Stance choose_stance(const ReachabilityScorer& scorer, const std::vector<Candidate>& candidates,
                     const std::vector<Eigen::Vector3d>& obstacles_W, const StanceSearch& search) {
  require_input(!candidates.empty(), "stance search: no candidates to reach");
  require_input(search.min_distance >= 0.0 && search.max_distance >= search.min_distance && search.distance_step > 0.0 &&
                    search.bearings > 0 && search.max_candidates > 0,
                "stance search: distances must be 0 <= min <= max with a positive step, bearings and max_candidates "
                "positive");
  const auto position = [](const Candidate& c) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& X : c.end_effector_poses) mean += X.translation();
    return Eigen::Vector3d(mean / double(std::max<std::size_t>(1, c.end_effector_poses.size())));
  };
  // Seeds: the most certain candidates, each at least seed_spacing from the others, so that
  // separate objects (a desk, a shelf across the room) each get their own search; the stances of
  // a seed are scored on the candidates within reach of it.
  std::vector<Eigen::Vector3d> seeds;
  for (const auto& c : candidates) {
    const Eigen::Vector3d p = position(c);
    if (!p.allFinite()) continue;
    bool near = false;
    for (const auto& q : seeds) near = near || (q - p).head<2>().norm() < search.seed_spacing;
    if (!near) seeds.push_back(p);
    if (seeds.size() == search.seeds) break;
  }
  require_input(!seeds.empty(), "stance search: no candidate has a finite position");
  // The obstacles that can stand in a footprint, flattened to the floor.
  std::vector<Eigen::Vector2d> columns;
  for (const auto& p : obstacles_W) {
    if (p.allFinite() && p.z() > search.clear_from && p.z() < search.clear_to) columns.emplace_back(p.x(), p.y());
  }
  double extent = 0.0;  // the footprint's reach from the base
  for (const auto& disc : search.footprint) {
    require_input(disc.allFinite() && disc.z() >= 0.0, "stance search: a footprint disc needs a finite centre and radius >= 0");
    extent = std::max(extent, disc.head<2>().norm() + disc.z());
  }
  // Whether a base at `at`, turned by `yaw`, keeps every seen point out of its footprint.
  const auto clear = [&](const Eigen::Vector2d& at, double yaw) {
    const Eigen::Rotation2Dd R(yaw);
    for (const auto& q : columns) {
      if ((q - at).squaredNorm() > extent * extent) continue;
      for (const auto& disc : search.footprint) {
        if ((q - at - R * disc.head<2>()).squaredNorm() < disc.z() * disc.z()) return false;
      }
    }
    return true;
  };
  const double reach = search.max_distance + search.arm_reach;
  Stance best;
  for (const auto& seed : seeds) {
    std::vector<Candidate> local;
    for (const auto& c : candidates) {
      if ((position(c) - seed).head<2>().norm() < reach) local.push_back(c);
      if (local.size() == search.max_candidates) break;
    }
    for (double distance = search.min_distance; distance <= search.max_distance + 1e-9; distance += search.distance_step) {
      for (int k = 0; k < search.bearings; ++k) {
        const double bearing = 2.0 * M_PI * k / search.bearings;
        const Eigen::Vector2d at = seed.head<2>() + distance * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
        if (std::any_of(search.excluded.begin(), search.excluded.end(),
                        [&](const Eigen::Vector2d& e) { return (e - at).norm() < search.exclusion_radius; })) {
          continue;
        }
        const double facing = std::atan2(seed.y() - at.y(), seed.x() - at.x());
        for (double offset : search.yaw_offsets) {
          const double yaw = facing + offset * M_PI / 180.0;
          if (!clear(at, yaw)) {
            ++best.blocked;
            continue;
          }
          const geometry::Pose3 X_WB(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                                     Eigen::Vector3d(at.x(), at.y(), 0.0));
          ++best.evaluated;
          double score = 0.0;
          std::size_t reachable = 0;
          for (const auto& s : scorer.score(local, X_WB)) {
            if (!s.reachable) continue;
            ++reachable;
            score += s.stability;
          }
          if (score > best.score) best.X_WB = X_WB, best.score = score, best.reachable = reachable;
        }
      }
    }
  }
  return best;
}

}  // namespace afford::reachability
