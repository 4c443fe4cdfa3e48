// Where the robot should stand for a task: the base pose on the floor from which the stability
// maps reach the task's candidates best (whole-body paper eq. 12-13 evaluated over base poses
// instead of one), clear of what the camera saw.
#pragma once

#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/reachability/reachable.hpp"

namespace afford::reachability {

// What the camera saw, as the nearest seen surface in each direction from it (directions binned
// on its image plane, `bin` wide in tangent). A floor position farther than a seen surface in its
// direction lies behind a wall or a table top: the camera never saw that floor, nor the way to it.
class SeenFrom {
 public:
  // points_W: what the camera at X_WC saw, in the world frame. Points behind the camera or not
  // finite are skipped.
  SeenFrom(const std::vector<Eigen::Vector3d>& points_W, const geometry::Pose3& X_WC, double bin = 0.008);
  // Whether p_W lies more than `margin` beyond the nearest surface seen in its direction [m].
  // A direction out of view or with nothing seen is not hidden: nothing says it is occupied.
  bool hidden(const Eigen::Vector3d& p_W, double margin) const;
  // Whether the camera saw a surface at p_W: a seen range within `margin` of its range in its
  // direction or the next one [m].
  bool seen(const Eigen::Vector3d& p_W, double margin) const;
  Eigen::Vector3d camera_position() const { return X_CW_.inverse().translation(); }

 private:
  // The bin of p_W's direction (possibly outside the grid) and its range; false when behind the
  // camera or with nothing seen at all.
  bool bin_of(const Eigen::Vector3d& p_W, int& u, int& v, double& range) const;
  // The nearest range seen in bin (u, v); +inf outside the grid or where nothing was seen.
  float nearest(int u, int v) const;
  geometry::Pose3 X_CW_;
  double bin_ = 0.008;
  int u0_ = 0, v0_ = 0, width_ = 0, height_ = 0;
  std::vector<float> nearest_;  // per bin, the nearest range seen [m]; +inf when none
};

struct StanceSearch {
  // Up to `seeds` of the most certain candidates, at least seed_spacing apart [m], are searched
  // around: base positions on the floor (z = 0) on rings around the seed [m], at `bearings`
  // directions, each facing the seed turned by each of `yaw_offsets` [deg], scored on the
  // candidates within max_distance + arm_reach of the seed.
  std::size_t seeds = 8;
  double seed_spacing = 0.5;
  double min_distance = 0.3, max_distance = 0.9, distance_step = 0.15;
  double arm_reach = 0.8;
  int bearings = 16;
  std::vector<double> yaw_offsets{-30.0, 0.0, 30.0};
  // The robot's footprint: discs x y radius in the base frame [m] (its body, and its hands where
  // they are before the reach) in which no seen point may lie between these heights (the floor
  // and what a foot steps over below, the head above) [m].
  std::vector<Eigen::Vector3d> footprint{Eigen::Vector3d(0.0, 0.0, 0.35)};
  double clear_from = 0.08, clear_to = 1.8;
  // With a view: a stance is refused when the floor on the straight way to it from below the
  // camera lies more than hidden_margin behind what the camera saw (behind a wall, across a
  // table) [m], and, farther than unseen_radius from below the camera, when the camera did not
  // see the floor where it stands (a robot carrying the camera may step that far unseen; beyond,
  // unseen floor may be anywhere, even behind a wall seen only up to the view's edge) [m].
  // Without a view, unseen floor counts as clear.
  const SeenFrom* seen_from = nullptr;
  double hidden_margin = 0.25;
  double unseen_radius = 1.5;
  // Stances already tried: none within exclusion_radius of them is chosen again [m].
  std::vector<Eigen::Vector2d> excluded;
  double exclusion_radius = 0.4;
  // At most this many candidates are scored per stance (the most certain first).
  std::size_t max_candidates = 200;
};

struct Stance {
  geometry::Pose3 X_WB;
  double score = 0.0;             // the sum of eq. 12 stability over the reachable candidates
  std::size_t reachable = 0;      // candidates in H_R (eq. 13) from it
  std::size_t evaluated = 0;      // stances scored (clear of obstacles)
  std::size_t blocked = 0;        // stances refused for a seen point in the footprint
  std::size_t hidden = 0;         // stances refused for lying or being reached where the camera did not see
  std::size_t out_of_height = 0;  // candidates above or below every height the maps reach
  std::string describe() const;
};

// The best stance for `candidates` (world frame; certainty-ordered is best, see max_candidates),
// with `obstacles_W` the points seen in the world. Score 0 and reachable 0 when no stance reaches
// any of them. Throws InvalidInput for empty candidates or bad search parameters.
Stance choose_stance(const ReachabilityScorer& scorer, const std::vector<Candidate>& candidates,
                     const std::vector<Eigen::Vector3d>& obstacles_W, const StanceSearch& search = {});

}  // namespace afford::reachability
