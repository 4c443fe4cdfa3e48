#include "afford/reachability/stance.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "afford/common/error.hpp"

namespace afford::reachability {

std::string Stance::describe() const {
  const Eigen::Vector3d p = X_WB.translation();
  const Eigen::Vector3d x = X_WB.rotation() * Eigen::Vector3d::UnitX();
  char text[320];
  std::snprintf(
      text, sizeof(text),
      "base at (%.2f, %.2f) facing %.0f deg: %zu candidate(s) reachable, stability sum %.2f "
      "(%zu stances scored, %zu blocked, %zu where the camera did not see; %zu candidate(s) at heights the "
      "maps never reach)",
      p.x(), p.y(), std::atan2(x.y(), x.x()) * 180.0 / M_PI, reachable, score, evaluated, blocked, hidden,
      out_of_height);
  return text;
}

SeenFrom::SeenFrom(const std::vector<Eigen::Vector3d>& points_W, const geometry::Pose3& X_WC, double bin)
    : X_CW_(X_WC.inverse()), bin_(bin) {
  require_input(std::isfinite(bin) && bin > 0.0, "seen-from view: the direction bin must be positive");
  // Directions as image-plane tangents x/z, y/z, limited to a 140 degree cone.
  constexpr double kMaxTangent = 2.75;
  std::vector<std::pair<Eigen::Vector2i, float>> seen;
  seen.reserve(points_W.size());
  Eigen::Vector2i low(std::numeric_limits<int>::max(), std::numeric_limits<int>::max()), high = -low;
  for (const auto& p : points_W) {
    const Eigen::Vector3d q = X_CW_ * p;
    if (!q.allFinite() || q.z() <= 1e-3) continue;
    const Eigen::Vector2d t(q.x() / q.z(), q.y() / q.z());
    if (t.cwiseAbs().maxCoeff() > kMaxTangent) continue;
    const Eigen::Vector2i cell(static_cast<int>(std::floor(t.x() / bin_)),
                               static_cast<int>(std::floor(t.y() / bin_)));
    low = low.cwiseMin(cell);
    high = high.cwiseMax(cell);
    seen.emplace_back(cell, static_cast<float>(q.norm()));
  }
  if (seen.empty()) return;
  u0_ = low.x(), v0_ = low.y();
  width_ = high.x() - low.x() + 1, height_ = high.y() - low.y() + 1;
  nearest_.assign(static_cast<std::size_t>(width_) * height_, std::numeric_limits<float>::infinity());
  for (const auto& [cell, range] : seen) {
    float& n = nearest_[static_cast<std::size_t>(cell.y() - v0_) * width_ + (cell.x() - u0_)];
    n = std::min(n, range);
  }
}

bool SeenFrom::bin_of(const Eigen::Vector3d& p_W, int& u, int& v, double& range) const {
  const Eigen::Vector3d q = X_CW_ * p_W;
  if (nearest_.empty() || !q.allFinite() || q.z() <= 1e-3) return false;
  u = static_cast<int>(std::floor(q.x() / q.z() / bin_)) - u0_;
  v = static_cast<int>(std::floor(q.y() / q.z() / bin_)) - v0_;
  range = q.norm();
  return true;
}

float SeenFrom::nearest(int u, int v) const {
  if (u < 0 || v < 0 || u >= width_ || v >= height_) return std::numeric_limits<float>::infinity();
  return nearest_[static_cast<std::size_t>(v) * width_ + u];
}

bool SeenFrom::seen(const Eigen::Vector3d& p_W, double margin) const {
  int u = 0, v = 0;
  double range = 0.0;
  if (!bin_of(p_W, u, v, range)) return false;
  for (int dv = -1; dv <= 1; ++dv) {
    for (int du = -1; du <= 1; ++du) {
      if (std::abs(nearest(u + du, v + dv) - range) <= margin) return true;  // inf - range is never within
    }
  }
  return false;
}

bool SeenFrom::hidden(const Eigen::Vector3d& p_W, double margin) const {
  int u = 0, v = 0;
  double range = 0.0;
  return bin_of(p_W, u, v, range) && nearest(u, v) < range - margin;
}

namespace {

Eigen::Vector3d mean_position(const Candidate& c) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& X : c.end_effector_poses) mean += X.translation();
  return Eigen::Vector3d(mean / double(std::max<std::size_t>(1, c.end_effector_poses.size())));
}

// With the base on the floor, a candidate above or below every height the maps reach (an edge of
// the floor, the ceiling) is out of reach from any stance: it neither seeds a search nor is
// scored, so that it cannot crowd out the ones that can be reached.
std::vector<Candidate> within_reached_heights(const ReachabilityScorer& scorer,
                                              const std::vector<Candidate>& candidates) {
  double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;
  for (const auto& m : scorer.maps()) {
    const auto [low, high] = m.map->reached_heights();
    lowest = std::min(lowest, low);
    highest = std::max(highest, high);
  }
  std::vector<Candidate> within;
  for (const auto& c : candidates) {
    const bool inside =
        std::all_of(c.end_effector_poses.begin(), c.end_effector_poses.end(), [&](const geometry::Pose3& X) {
          return X.translation().z() >= lowest && X.translation().z() <= highest;
        });
    if (inside && !c.end_effector_poses.empty()) within.push_back(c);
  }
  return within;
}

// Seeds: the most certain candidates, each at least seed_spacing from the others, so that
// separate objects (a desk, a shelf across the room) each get their own search.
std::vector<Eigen::Vector3d> search_seeds(const std::vector<Candidate>& within, const StanceSearch& search) {
  std::vector<Eigen::Vector3d> seeds;
  for (const auto& c : within) {
    const Eigen::Vector3d p = mean_position(c);
    if (!p.allFinite()) continue;
    bool near = false;
    for (const auto& q : seeds) near = near || (q - p).head<2>().norm() < search.seed_spacing;
    if (!near) seeds.push_back(p);
    if (seeds.size() == search.seeds) break;
  }
  require_input(!seeds.empty(), "stance search: no candidate has a finite position");
  return seeds;
}

// Where a base may stand: its footprint clear of what the camera saw, and the walk to it from
// below the camera in view.
class StanceGround {
 public:
  StanceGround(const std::vector<Eigen::Vector3d>& obstacles_W, const StanceSearch& search)
      : search_(search) {
    // The obstacles that can stand in a footprint, flattened to the floor.
    for (const auto& p : obstacles_W) {
      if (p.allFinite() && p.z() > search.clear_from && p.z() < search.clear_to)
        columns_.emplace_back(p.x(), p.y());
    }
    for (const auto& disc : search.footprint) {
      require_input(disc.allFinite() && disc.z() >= 0.0,
                    "stance search: a footprint disc needs a finite centre and radius >= 0");
      extent_ = std::max(extent_, disc.head<2>().norm() + disc.z());
    }
  }

  // Whether a base at `at`, turned by `yaw`, keeps every seen point out of its footprint.
  bool clear(const Eigen::Vector2d& at, double yaw) const {
    const Eigen::Rotation2Dd R(yaw);
    for (const auto& q : columns_) {
      if ((q - at).squaredNorm() > extent_ * extent_) continue;
      for (const auto& disc : search_.footprint) {
        if ((q - at - R * disc.head<2>()).squaredNorm() < disc.z() * disc.z()) return false;
      }
    }
    return true;
  }

  // Whether the floor on the way from below the camera to `at` (a straight walk) runs behind
  // something the camera saw: the stance is then behind a wall or across a table.
  bool unseen_way(const Eigen::Vector2d& at) const {
    if (!search_.seen_from) return false;
    const Eigen::Vector2d from = search_.seen_from->camera_position().head<2>();
    const Eigen::Vector3d on_floor(at.x(), at.y(), 0.0);
    if ((at - from).norm() > search_.unseen_radius &&
        !search_.seen_from->seen(on_floor, search_.hidden_margin))
      return true;
    const int steps = static_cast<int>(std::ceil((at - from).norm() / 0.1));
    for (int k = steps; k >= 0; --k) {  // from the stance back, where hidden floor is likeliest
      const Eigen::Vector2d p = from + (at - from) * (steps > 0 ? double(k) / steps : 1.0);
      if (search_.seen_from->hidden(Eigen::Vector3d(p.x(), p.y(), 0.0), search_.hidden_margin)) return true;
    }
    return false;
  }

 private:
  const StanceSearch& search_;
  std::vector<Eigen::Vector2d> columns_;
  double extent_ = 0.0;  // the footprint's reach from the base
};

// The stances around one seed (rings of distances, bearings, yaws facing it), each scored on the
// candidates within reach of the seed; the best so far and the counts go to `best`.
void search_around(const Eigen::Vector3d& seed, const std::vector<Candidate>& within,
                   const ReachabilityScorer& scorer, const StanceGround& ground, const StanceSearch& search,
                   Stance& best) {
  const double reach = search.max_distance + search.arm_reach;
  std::vector<Candidate> local;
  for (const auto& c : within) {
    if ((mean_position(c) - seed).head<2>().norm() < reach) local.push_back(c);
    if (local.size() == search.max_candidates) break;
  }
  for (double distance = search.min_distance; distance <= search.max_distance + 1e-9;
       distance += search.distance_step) {
    for (int k = 0; k < search.bearings; ++k) {
      const double bearing = 2.0 * M_PI * k / search.bearings;
      const Eigen::Vector2d at =
          seed.head<2>() + distance * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
      if (std::any_of(search.excluded.begin(), search.excluded.end(),
                      [&](const Eigen::Vector2d& e) { return (e - at).norm() < search.exclusion_radius; })) {
        continue;
      }
      if (ground.unseen_way(at)) {
        best.hidden += search.yaw_offsets.size();
        continue;
      }
      const double facing = std::atan2(seed.y() - at.y(), seed.x() - at.x());
      for (double offset : search.yaw_offsets) {
        const double yaw = facing + offset * M_PI / 180.0;
        if (!ground.clear(at, yaw)) {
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

}  // namespace

Stance choose_stance(const ReachabilityScorer& scorer, const std::vector<Candidate>& candidates,
                     const std::vector<Eigen::Vector3d>& obstacles_W, const StanceSearch& search) {
  require_input(!candidates.empty(), "stance search: no candidates to reach");
  require_input(
      search.min_distance >= 0.0 && search.max_distance >= search.min_distance &&
          search.distance_step > 0.0 && search.bearings > 0 && search.max_candidates > 0,
      "stance search: distances must be 0 <= min <= max with a positive step, bearings and max_candidates "
      "positive");
  const std::vector<Candidate> within = within_reached_heights(scorer, candidates);
  Stance best;
  best.out_of_height = candidates.size() - within.size();
  if (within.empty()) return best;
  const std::vector<Eigen::Vector3d> seeds = search_seeds(within, search);
  const StanceGround ground(obstacles_W, search);
  for (const auto& seed : seeds) search_around(seed, within, scorer, ground, search, best);
  return best;
}

}  // namespace afford::reachability
