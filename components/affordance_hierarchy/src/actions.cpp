#include "afford/affordance_hierarchy/actions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <unordered_map>

#include "afford/common/error.hpp"

namespace afford::affordance_hierarchy {
namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;

std::uint32_t root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
  a = root(parent, a), b = root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

using Cell = std::array<std::int64_t, 3>;
struct CellHash {
  std::size_t operator()(const Cell& c) const {
    return std::size_t((std::uint64_t(c[0]) * 73856093u) ^ (std::uint64_t(c[1]) * 19349663u) ^
                       (std::uint64_t(c[2]) * 83492791u));
  }
};

// Each pose's neighbours: poses of the same primitive sampled at the same step, within
// link_factor steps, their grasp axes (z) at most link_angle apart.
std::vector<std::vector<std::uint32_t>> pose_neighbours(const std::vector<PoseSample>& poses, const ActionParams& params) {
  std::vector<std::vector<std::uint32_t>> out(poses.size());
  std::map<std::pair<std::uint32_t, double>, std::vector<std::uint32_t>> by_grid;
  for (std::uint32_t i = 0; i < poses.size(); ++i) {
    if (poses[i].step > 0.0) by_grid[{poses[i].primitive, poses[i].step}].push_back(i);
  }
  const double cos_link = std::cos(params.link_angle);
  std::vector<Eigen::Vector3d> z(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) z[i] = poses[i].pose.rotation() * Eigen::Vector3d::UnitZ();
  std::unordered_map<Cell, std::vector<std::uint32_t>, CellHash> cells;
  const auto cell_of = [](const Eigen::Vector3d& t, double size) {
    const Eigen::Vector3d c = (t / size).array().floor();
    return Cell{std::int64_t(c.x()), std::int64_t(c.y()), std::int64_t(c.z())};
  };
  for (const auto& [grid, members] : by_grid) {
    const double link = params.link_factor * grid.second;
    cells.clear();
    for (std::uint32_t i : members) cells[cell_of(poses[i].pose.translation(), link)].push_back(i);
    for (std::uint32_t i : members) {
      const Cell c = cell_of(poses[i].pose.translation(), link);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == cells.end()) continue;
            for (std::uint32_t j : it->second) {
              if (j == i) continue;
              if ((poses[i].pose.translation() - poses[j].pose.translation()).squaredNorm() > link * link) continue;
              if (z[i].dot(z[j]) < cos_link) continue;
              out[i].push_back(j);
            }
          }
    }
  }
  return out;
}

Eigen::Vector3d position(const Extraction& ex, const Extraction::Affordance& a) {
  const Eigen::Vector3d& t1 = ex.e1(a).translation();
  return a.bimanual() ? Eigen::Vector3d(0.5 * (t1 + ex.e2(a).translation())) : t1;
}

// The samples an action keeps: its most certain (the first of equals), then farthest-first among
// the certainty tier (every stride-th of it when it is large: the spread, not every sample, matters).
void keep_samples(const Extraction& ex, std::vector<std::uint32_t>& members, const ActionParams& params,
                  const Eigen::AlignedBox3d* focus, std::vector<std::uint32_t>& kept) {
  constexpr std::size_t kMaxTier = 4096;
  if (focus != nullptr) {  // the samples inside the focus, when the action reaches into it
    const auto inside = [&](std::uint32_t i) {
      const auto& a = ex.affordances[i];
      return focus->contains(ex.e1(a).translation()) && (!a.bimanual() || focus->contains(ex.e2(a).translation()));
    };
    if (std::any_of(members.begin(), members.end(), inside)) {
      members.erase(std::remove_if(members.begin(), members.end(), [&](std::uint32_t i) { return !inside(i); }),
                    members.end());
    }
  }
  std::uint32_t first = members[0];
  for (std::uint32_t i : members) {
    if (ex.affordances[i].certainty > ex.affordances[first].certainty) first = i;
  }
  const double floor = ex.affordances[first].certainty - params.certainty_tier;
  std::size_t in_tier = 0;
  for (std::uint32_t i : members) in_tier += ex.affordances[i].certainty >= floor;
  const std::size_t stride = (in_tier + kMaxTier - 1) / kMaxTier;
  std::vector<Eigen::Vector3d> at;
  std::vector<std::uint32_t> tier;
  std::size_t seen = 0;
  for (std::uint32_t i : members) {
    if (ex.affordances[i].certainty < floor || seen++ % stride != 0) continue;
    tier.push_back(i);
    at.push_back(position(ex, ex.affordances[i]));
  }
  kept.assign(1, first);
  std::vector<double> nearest(tier.size(), std::numeric_limits<double>::infinity());
  Eigen::Vector3d last = position(ex, ex.affordances[first]);
  while (kept.size() < std::min(params.max_samples, in_tier)) {
    std::size_t far = 0;
    double far_d = -1.0;
    for (std::size_t k = 0; k < tier.size(); ++k) {
      nearest[k] = std::min(nearest[k], (at[k] - last).squaredNorm());
      if (nearest[k] > far_d) far_d = nearest[k], far = k;
    }
    if (far_d <= 0.0) break;  // the rest coincide with samples kept
    kept.push_back(tier[far]);
    last = at[far];
  }
}

}  // namespace

void ActionParams::validate() const {
  const auto check = [](bool ok, const std::string& what) {
    require_input(ok, "affordance actions: " + what);
  };
  check(std::isfinite(link_factor) && link_factor > 0.0, "link_factor = " + std::to_string(link_factor) + " must be > 0");
  check(std::isfinite(link_angle) && link_angle >= 0.0 && link_angle <= M_PI,
        "link_angle = " + std::to_string(link_angle) + " is not in [0, pi]");
  check(max_samples >= 1, "max_samples must be at least 1");
  check(std::isfinite(certainty_tier) && certainty_tier >= 0.0 && certainty_tier <= 1.0,
        "certainty_tier = " + std::to_string(certainty_tier) + " is not in [0, 1]");
}

void group_actions(const Extraction& ex, const ActionParams& params, std::vector<Action>& out,
                   const Eigen::AlignedBox3d* focus) {
  out.clear();
  const std::size_t n = ex.affordances.size();
  if (n == 0) return;
  const std::vector<std::vector<std::uint32_t>> neighbours = pose_neighbours(ex.poses, params);
  std::vector<std::vector<std::uint32_t>> by_label(ex.labels.size());
  for (std::uint32_t i = 0; i < n; ++i) by_label.at(ex.affordances[i].label).push_back(i);

  // region[i]: a representative affordance of i's action (the union-find root for unimanual
  // samples, the family's first pair for bimanual ones).
  std::vector<std::uint32_t> region(n);
  for (std::uint32_t i = 0; i < n; ++i) region[i] = i;
  std::vector<std::uint32_t> at(ex.poses.size(), kNone), pose_parent(ex.poses.size());
  std::vector<std::uint32_t> rank(ex.poses.size()), hand_poses, family_table;
  std::unordered_map<std::uint64_t, std::uint32_t> family;
  for (const auto& members : by_label) {
    // Unimanual: samples at neighbouring poses are one region.
    for (std::uint32_t i : members) {
      const auto& a = ex.affordances[i];
      if (a.bimanual()) continue;
      if (at[a.e1] != kNone) unite(region, i, at[a.e1]);  // the same pose twice
      at[a.e1] = i;
    }
    for (std::uint32_t i : members) {
      const auto& a = ex.affordances[i];
      if (a.bimanual()) continue;
      for (std::uint32_t q : neighbours[a.e1]) {
        if (at[q] != kNone) unite(region, i, at[q]);
      }
    }
    for (std::uint32_t i : members) {
      if (!ex.affordances[i].bimanual()) at[ex.affordances[i].e1] = kNone;
    }
    // Bimanual: the regions of this label's hand poses, then one family per pair of regions.
    hand_poses.clear();
    for (std::uint32_t i : members) {
      const auto& a = ex.affordances[i];
      if (!a.bimanual()) continue;
      for (std::uint32_t p : {a.e1, a.e2}) {
        if (at[p] == kNone) at[p] = p, pose_parent[p] = p, hand_poses.push_back(p);
      }
    }
    if (hand_poses.empty()) continue;
    for (std::uint32_t p : hand_poses) {
      for (std::uint32_t q : neighbours[p]) {
        if (at[q] != kNone) unite(pose_parent, p, q);
      }
    }
    // Compact region numbers, and a table of families by the pair of them.
    std::uint32_t regions = 0;
    for (std::uint32_t p : hand_poses) {
      if (root(pose_parent, p) == p) rank[p] = regions++;
    }
    const bool dense = std::size_t(regions) * regions <= 1u << 20;
    if (dense) family_table.assign(std::size_t(regions) * regions, kNone);
    family.clear();
    for (std::uint32_t i : members) {
      const auto& a = ex.affordances[i];
      if (!a.bimanual()) continue;
      std::uint32_t c1 = rank[root(pose_parent, a.e1)], c2 = rank[root(pose_parent, a.e2)];
      if (c1 > c2) std::swap(c1, c2);
      if (dense) {
        std::uint32_t& f = family_table[std::size_t(c1) * regions + c2];
        if (f == kNone) f = i;
        region[i] = f;
      } else {
        region[i] = family.try_emplace((std::uint64_t(c1) << 32) | c2, i).first->second;
      }
    }
    for (std::uint32_t p : hand_poses) at[p] = kNone;
  }

  // The actions in the order of their first sample.
  std::vector<std::uint32_t> action_of(n, kNone);
  std::vector<std::vector<std::uint32_t>> members;
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto& a = ex.affordances[i];
    const std::uint32_t r = a.bimanual() ? region[i] : root(region, i);
    if (action_of[r] == kNone) {
      action_of[r] = std::uint32_t(out.size());
      out.push_back({a.label, a.primitive, a.bimanual(), 0, {}});
      members.emplace_back();
    }
    members[action_of[r]].push_back(i);
  }
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].size = std::uint32_t(members[k].size());
    // members[k] is in index order: the first of equally certain samples is the earliest.
    keep_samples(ex, members[k], params, focus, out[k].samples);
  }
}

}  // namespace afford::affordance_hierarchy
