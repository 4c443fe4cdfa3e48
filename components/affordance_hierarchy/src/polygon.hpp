// A plane primitive's boundary as a 2D polygon in its own frame, and the even-odd inside test.
// Internal to afford_affordance_hierarchy_core (properties and sampling share it).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "afford/domain/primitive.hpp"

namespace afford::affordance_hierarchy::detail {

// The boundary in the plane's frame P (x, y of X_PF * b).
inline std::vector<Eigen::Vector2d> plane_polygon(const domain::Primitive& p) {
  const geometry::Pose3 X_PF = p.pose.inverse();
  std::vector<Eigen::Vector2d> polygon;
  polygon.reserve(p.boundary.size());
  for (const auto& b : p.boundary) polygon.push_back((X_PF * b).head<2>());
  return polygon;
}

// The even-odd rule's test of the edge from vertex j to vertex i: does the ray from q along +x
// cross it?
inline bool crosses_ray(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
  return (a.y() > q.y()) != (b.y() > q.y()) &&
         q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x();
}

// Even-odd rule.
inline bool inside(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q) {
  bool in = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    if (crosses_ray(polygon[i], polygon[j], q)) in = !in;
  }
  return in;
}

// The edges of a polygon that a line along the unit direction u may cross, found by the line's
// offset s(q) = u x q (2D cross product) instead of by testing every edge. Edge k (from vertex k-1
// to k) spans the offsets of its two ends; the offsets are cut into bins, and each bin lists the
// edges whose span, widened by one bin either way, meets it. A line crosses only edges listed in
// its bin, so a query visits a handful of edges, and the caller's own test of each gives the same
// answer as over all of them (the widening also covers rounding and a line whose direction is
// within `serves` of u). Edges with skip[k] set are left out.
class EdgeSlabs {
 public:
  EdgeSlabs(const std::vector<Eigen::Vector2d>& polygon, const std::vector<std::uint8_t>* skip,
            const Eigen::Vector2d& u)
      : u_(u) {
    const std::size_t n = polygon.size();
    if (n == 0) return;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    Eigen::Vector2d box_lo = polygon[0], box_hi = polygon[0];
    for (const auto& p : polygon) {
      const double s = offset(p);
      lo = std::min(lo, s), hi = std::max(hi, s);
      box_lo = box_lo.cwiseMin(p), box_hi = box_hi.cwiseMax(p);
    }
    diameter_ = (box_hi - box_lo).norm();
    bins_ = int(std::clamp<std::size_t>(n / 2, 1, 1u << 14));
    origin_ = lo;
    width_ = std::max((hi - lo) / bins_, 1e-6);
    start_.assign(std::size_t(bins_) + 1, 0);
    const auto span = [&](std::size_t k, int& first, int& last) {
      const double s1 = offset(polygon[k]), s0 = offset(polygon[k == 0 ? n - 1 : k - 1]);
      first = std::max(0, bin_of(std::min(s0, s1)) - 1);
      last = std::min(bins_ - 1, bin_of(std::max(s0, s1)) + 1);
    };
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::uint32_t> fill;
      if (pass == 1) {
        for (int b = 0; b < bins_; ++b) start_[b + 1] += start_[b];
        edges_.resize(start_[bins_]);
        fill.assign(start_.begin(), start_.end() - 1);
      }
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t j = k == 0 ? n - 1 : k - 1;  // the edge from j to k
        if (skip != nullptr && j < skip->size() && (*skip)[j]) continue;
        int first = 0, last = 0;
        span(k, first, last);
        for (int b = first; b <= last; ++b) {
          if (pass == 0) {
            ++start_[b + 1];
          } else {
            edges_[fill[b]++] = std::uint32_t(k);
          }
        }
      }
    }
  }

  const Eigen::Vector2d& direction() const { return u_; }

  // Whether a line along the unit direction v may be looked up here: the offsets along v and u of
  // any two points of the polygon differ by less than the widening.
  bool serves(const Eigen::Vector2d& v) const {
    return std::abs(u_.x() * v.y() - u_.y() * v.x()) * diameter_ < 0.5 * width_;
  }

  // f(j, k) for every edge (from vertex j to vertex k) a line through q may cross.
  template <class F>
  void for_each_edge(const Eigen::Vector2d& q, std::size_t vertices, F f) const {
    if (edges_.empty()) return;
    const int b = bin_of(offset(q));
    if (b < -1 || b > bins_) return;  // beyond the polygon's offsets by more than the widening
    const int c = std::clamp(b, 0, bins_ - 1);
    for (std::uint32_t e = start_[c]; e < start_[c + 1]; ++e) {
      const std::uint32_t k = edges_[e];
      f(k == 0 ? vertices - 1 : k - 1, std::size_t(k));
    }
  }

 private:
  double offset(const Eigen::Vector2d& p) const { return u_.x() * p.y() - u_.y() * p.x(); }
  int bin_of(double s) const {
    const double b = std::floor((s - origin_) / width_);
    return int(std::clamp(b, -2.0, double(bins_) + 1.0));
  }

  Eigen::Vector2d u_;
  double origin_ = 0.0, width_ = 1.0, diameter_ = 0.0;
  int bins_ = 0;
  std::vector<std::uint32_t> start_, edges_;
};

// The even-odd rule through an index of the polygon's edges along x (skip none).
inline bool inside(const std::vector<Eigen::Vector2d>& polygon, const EdgeSlabs& along_x,
                   const Eigen::Vector2d& q) {
  bool in = false;
  along_x.for_each_edge(q, polygon.size(), [&](std::size_t j, std::size_t i) {
    if (crosses_ray(polygon[i], polygon[j], q)) in = !in;
  });
  return in;
}

}  // namespace afford::affordance_hierarchy::detail
