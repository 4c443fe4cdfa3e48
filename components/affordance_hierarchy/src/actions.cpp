#include "afford/affordance_hierarchy/actions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>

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

// A cell of the neighbour grid as one key: 21 bits a coordinate (cells further apart than 2^21
// share keys, which only costs a distance test).
constexpr std::uint64_t kCoordinateMask = (1u << 21) - 1;
std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (std::uint64_t(x) & kCoordinateMask) << 42 | (std::uint64_t(y) & kCoordinateMask) << 21 |
         (std::uint64_t(z) & kCoordinateMask);
}

std::uint64_t mix(std::uint32_t grid, std::uint64_t key) {
  std::uint64_t h = key ^ (std::uint64_t(grid) * 0x9E3779B97F4A7C15ull);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  return h ^ (h >> 29);
}

Eigen::Vector3d position(const Extraction& ex, const Extraction::Affordance& a) {
  const Eigen::Vector3d& t1 = ex.e1(a).translation();
  return a.bimanual() ? Eigen::Vector3d(0.5 * (t1 + ex.e2(a).translation())) : t1;
}

// Counting sort of 0..n-1 by key(i) < buckets into compressed rows (start has buckets + 1
// entries); each row keeps index order.
template <class Key>
void rows_by(std::size_t n, std::size_t buckets, Key key, std::vector<std::uint32_t>& start,
             std::vector<std::uint32_t>& items, std::vector<std::uint32_t>& fill) {
  start.assign(buckets + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++start[key(i) + 1];
  for (std::size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
  fill.assign(start.begin(), start.end() - 1);
  items.resize(n);
  for (std::size_t i = 0; i < n; ++i) items[fill[key(i)]++] = std::uint32_t(i);
}

}  // namespace

void ActionParams::validate() const {
  const auto check = [](bool ok, const std::string& what) {
    require_input(ok, "affordance actions: " + what);
  };
  check(std::isfinite(link_factor) && link_factor > 0.0,
        "link_factor = " + std::to_string(link_factor) + " must be > 0");
  check(std::isfinite(link_angle) && link_angle >= 0.0 && link_angle <= M_PI,
        "link_angle = " + std::to_string(link_angle) + " is not in [0, pi]");
  check(max_samples >= 1, "max_samples must be at least 1");
  check(std::isfinite(certainty_tier) && certainty_tier >= 0.0 && certainty_tier <= 1.0,
        "certainty_tier = " + std::to_string(certainty_tier) + " is not in [0, 1]");
}

ActionGrouper::ActionGrouper(const ActionParams& params) : params_(params) { params_.validate(); }

const ActionGrouper::Cell* ActionGrouper::find(std::uint32_t grid, std::uint64_t key) const {
  const std::size_t mask = table_.size() - 1;
  for (std::size_t slot = mix(grid, key) & mask;; slot = (slot + 1) & mask) {
    const Cell& c = table_[slot];
    if (c.count == 0) return nullptr;
    if (c.key == key && c.grid == grid) return &c;
  }
}

// The poses' sites and the sites' links. A site is a place of one grid (the poses of one
// primitive sampled at one step) with one grasp axis: the turns about z that S_red samples at a
// place, consecutive in the pose list. Its poses are all neighbours of each other. Two sites are
// linked (each to those with a larger index) when they lie within link_factor steps and their
// grasp axes (z) are at most link_angle apart: then every pose of one neighbours every pose of
// the other. Found through a hash of link-sized cells: a linked site lies in one of the 27 cells
// around. Poses sampled without a step are sites of their own, with no links.
void ActionGrouper::link_sites(const Extraction& ex) {
  const auto& poses = ex.poses;
  std::map<std::pair<std::uint32_t, double>, std::uint32_t> grids;
  std::vector<double> link_of;  // per grid
  const double cos_link = std::cos(params_.link_angle);
  const double cos_site = std::max(cos_link, std::cos(1e-6));
  entries_.clear();
  site_of_.resize(poses.size());
  site_z_.clear();
  std::uint32_t sites = 0;
  const auto cell_of = [](const Eigen::Vector3d& t, double size) {
    const Eigen::Vector3d c = (t / size).array().floor();
    return std::array<std::int64_t, 3>{std::int64_t(c.x()), std::int64_t(c.y()), std::int64_t(c.z())};
  };
  for (std::uint32_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d z = poses[i].pose.rotation() * Eigen::Vector3d::UnitZ();
    const bool gridded = poses[i].step > 0.0;
    if (gridded && i > 0 && site_of_[i - 1] + 1 == sites && poses[i - 1].step == poses[i].step &&
        poses[i - 1].primitive == poses[i].primitive &&
        poses[i - 1].pose.translation() == poses[i].pose.translation() && site_z_.back().dot(z) >= cos_site &&
        !entries_.empty() && entries_.back().site == sites - 1) {
      site_of_[i] = sites - 1;  // another turn at the last site
      continue;
    }
    site_of_[i] = sites++;
    site_z_.push_back(z);
    if (!gridded) continue;
    const auto [it, added] =
        grids.try_emplace({poses[i].primitive, poses[i].step}, std::uint32_t(grids.size()));
    if (added) link_of.push_back(params_.link_factor * poses[i].step);
    const auto c = cell_of(poses[i].pose.translation(), link_of[it->second]);
    entries_.push_back({cell_key(c[0], c[1], c[2]), it->second, site_of_[i], i});
  }
  by_cell_ = entries_;
  auto& by_cell = by_cell_;
  std::sort(by_cell.begin(), by_cell.end(), [](const Entry& a, const Entry& b) {
    return a.grid != b.grid ? a.grid < b.grid : a.key != b.key ? a.key < b.key : a.site < b.site;
  });
  std::size_t runs = 0;
  for (std::size_t k = 0; k < by_cell.size(); ++k) {
    runs += k == 0 || by_cell[k].key != by_cell[k - 1].key || by_cell[k].grid != by_cell[k - 1].grid;
  }
  std::size_t capacity = 16;
  while (capacity < 2 * runs) capacity *= 2;
  table_.assign(capacity, Cell{});
  for (std::size_t k = 0; k < by_cell.size();) {
    std::size_t end = k + 1;
    while (end < by_cell.size() && by_cell[end].key == by_cell[k].key && by_cell[end].grid == by_cell[k].grid)
      ++end;
    std::size_t slot = mix(by_cell[k].grid, by_cell[k].key) & (capacity - 1);
    while (table_[slot].count != 0) slot = (slot + 1) & (capacity - 1);
    table_[slot] = {by_cell[k].key, by_cell[k].grid, std::uint32_t(k), std::uint32_t(end - k)};
    k = end;
  }
  links_.clear();
  for (const Entry& e : entries_) {
    const double link = link_of[e.grid];
    const Eigen::Vector3d& ti = poses[e.pose].pose.translation();
    const auto c = cell_of(ti, link);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Cell* cell = find(e.grid, cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
          if (cell == nullptr) continue;
          for (std::uint32_t k = cell->first; k < cell->first + cell->count; ++k) {
            const Entry& f = by_cell[k];
            if (f.site <= e.site) continue;
            if ((ti - poses[f.pose].pose.translation()).squaredNorm() > link * link) continue;
            if (site_z_[e.site].dot(site_z_[f.site]) < cos_link) continue;
            links_.emplace_back(e.site, f.site);
          }
        }
  }
  next_start_.assign(std::size_t(sites) + 1, 0);
  for (const auto& [i, j] : links_) ++next_start_[i + 1];
  for (std::size_t i = 0; i < sites; ++i) next_start_[i + 1] += next_start_[i];
  fill_.assign(next_start_.begin(), next_start_.end() - 1);
  next_.resize(links_.size());
  for (const auto& [i, j] : links_) next_[fill_[i]++] = j;
}

// The samples an action keeps (members_ in index order): its most certain (the first of equals),
// then farthest-first among the certainty tier (every stride-th of it when it is large: the
// spread, not every sample, matters).
void ActionGrouper::keep_samples(const Extraction& ex, const Eigen::AlignedBox3d* focus,
                                 std::vector<std::uint32_t>& kept) {
  constexpr std::size_t kMaxTier = 4096;
  auto& members = members_;
  if (focus != nullptr) {  // the samples inside the focus, when the action reaches into it
    const auto inside = [&](std::uint32_t i) {
      const auto& a = ex.affordances[i];
      return focus->contains(ex.e1(a).translation()) &&
             (!a.bimanual() || focus->contains(ex.e2(a).translation()));
    };
    if (std::any_of(members.begin(), members.end(), inside)) {
      members.erase(
          std::remove_if(members.begin(), members.end(), [&](std::uint32_t i) { return !inside(i); }),
          members.end());
    }
  }
  std::uint32_t first = members[0];
  for (std::uint32_t i : members) {
    if (ex.affordances[i].certainty > ex.affordances[first].certainty) first = i;
  }
  const double floor = ex.affordances[first].certainty - params_.certainty_tier;
  std::size_t in_tier = 0;
  for (std::uint32_t i : members) in_tier += ex.affordances[i].certainty >= floor;
  const std::size_t stride = (in_tier + kMaxTier - 1) / kMaxTier;
  tier_.clear();
  tier_at_.clear();
  std::size_t seen = 0;
  for (std::uint32_t i : members) {
    if (ex.affordances[i].certainty < floor || seen++ % stride != 0) continue;
    tier_.push_back(i);
    tier_at_.push_back(position(ex, ex.affordances[i]));
  }
  kept.assign(1, first);
  nearest_.assign(tier_.size(), std::numeric_limits<double>::infinity());
  Eigen::Vector3d last = position(ex, ex.affordances[first]);
  while (kept.size() < std::min(params_.max_samples, in_tier)) {
    std::size_t far = 0;
    double far_d = -1.0;
    for (std::size_t k = 0; k < tier_.size(); ++k) {
      nearest_[k] = std::min(nearest_[k], (tier_at_[k] - last).squaredNorm());
      if (nearest_[k] > far_d) far_d = nearest_[k], far = k;
    }
    if (far_d <= 0.0) break;  // the rest coincide with samples kept
    kept.push_back(tier_[far]);
    last = tier_at_[far];
  }
}

void ActionGrouper::group(const Extraction& ex, std::vector<Action>& out, const Eigen::AlignedBox3d* focus) {
  out.clear();
  const std::size_t n = ex.affordances.size();
  if (n == 0) return;
  for (const auto& a : ex.affordances) {
    if (a.label >= ex.labels.size() || a.e1 >= ex.poses.size() || (a.bimanual() && a.e2 >= ex.poses.size())) {
      throw InvalidInput(
          "affordance actions: an affordance refers to a label or pose the extraction does not have");
    }
  }
  link_sites(ex);
  const std::size_t sites = next_start_.size() - 1;
  rows_by(
      n, ex.labels.size(), [&](std::size_t i) { return ex.affordances[i].label; }, label_start_, by_label_,
      fill_);
  // region_[i]: a representative affordance of i's action (the union-find root for unimanual
  // samples: the first of its region; the family's first pair for bimanual ones).
  region_.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) region_[i] = i;
  at_.assign(sites, kNone);
  site_parent_.resize(sites);
  rank_.resize(sites);
  for (std::size_t label = 0; label < ex.labels.size(); ++label) {
    const std::uint32_t* const begin = by_label_.data() + label_start_[label];
    const std::uint32_t* const end = by_label_.data() + label_start_[label + 1];
    if (unimanual_regions(ex, begin, end)) bimanual_families(ex, begin, end);
  }
  collect_actions(ex, out, focus);
}

// The links of `site` to its neighbours (link_sites).
std::pair<const std::uint32_t*, const std::uint32_t*> ActionGrouper::neighbours(std::uint32_t site) const {
  return {next_.data() + next_start_[site], next_.data() + next_start_[site + 1]};
}

// Unimanual: the samples at one site, and at linked sites, are one region. True when the label's
// affordances [begin, end) include bimanual ones.
bool ActionGrouper::unimanual_regions(const Extraction& ex, const std::uint32_t* begin,
                                      const std::uint32_t* end) {
  bool any_bimanual = false;
  touched_.clear();
  for (const std::uint32_t* m = begin; m != end; ++m) {
    const auto& a = ex.affordances[*m];
    if (a.bimanual()) {
      any_bimanual = true;
      continue;
    }
    const std::uint32_t s = site_of_[a.e1];
    if (at_[s] == kNone) {
      at_[s] = *m;
      touched_.push_back(s);
    } else {
      unite(region_, *m, at_[s]);
    }
  }
  for (std::uint32_t s : touched_) {
    for (auto [t, t_end] = neighbours(s); t != t_end; ++t) {
      if (at_[*t] != kNone) unite(region_, at_[s], at_[*t]);
    }
  }
  for (std::uint32_t s : touched_) at_[s] = kNone;
  return any_bimanual;
}

// Bimanual: the regions of this label's hand sites, then one family per pair of regions
// (compact region numbers, and a table of families by the pair of them; a hash map when the
// table would be too large).
void ActionGrouper::bimanual_families(const Extraction& ex, const std::uint32_t* begin,
                                      const std::uint32_t* end) {
  touched_.clear();
  for (const std::uint32_t* m = begin; m != end; ++m) {
    const auto& a = ex.affordances[*m];
    if (!a.bimanual()) continue;
    for (std::uint32_t p : {a.e1, a.e2}) {
      const std::uint32_t s = site_of_[p];
      if (at_[s] == kNone) at_[s] = s, site_parent_[s] = s, touched_.push_back(s);
    }
  }
  for (std::uint32_t s : touched_) {
    for (auto [t, t_end] = neighbours(s); t != t_end; ++t) {
      if (at_[*t] != kNone) unite(site_parent_, s, *t);
    }
  }
  std::uint32_t regions = 0;
  for (std::uint32_t s : touched_) {
    if (root(site_parent_, s) == s) rank_[s] = regions++;
  }
  const bool dense = std::size_t(regions) * regions <= 1u << 20;
  if (dense) family_table_.assign(std::size_t(regions) * regions, kNone);
  family_.clear();
  for (const std::uint32_t* m = begin; m != end; ++m) {
    const auto& a = ex.affordances[*m];
    if (!a.bimanual()) continue;
    std::uint32_t c1 = rank_[root(site_parent_, site_of_[a.e1])],
                  c2 = rank_[root(site_parent_, site_of_[a.e2])];
    if (c1 > c2) std::swap(c1, c2);
    if (dense) {
      std::uint32_t& f = family_table_[std::size_t(c1) * regions + c2];
      if (f == kNone) f = *m;
      region_[*m] = f;
    } else {
      region_[*m] = family_.try_emplace((std::uint64_t(c1) << 32) | c2, *m).first->second;
    }
  }
  for (std::uint32_t s : touched_) at_[s] = kNone;
}

// The actions in the order of their first sample, and their members in index order, each with
// the samples it keeps.
void ActionGrouper::collect_actions(const Extraction& ex, std::vector<Action>& out,
                                    const Eigen::AlignedBox3d* focus) {
  const std::size_t n = ex.affordances.size();
  action_of_.assign(n, kNone);
  for (std::uint32_t i = 0; i < n; ++i) {
    const auto& a = ex.affordances[i];
    const std::uint32_t r = a.bimanual() ? region_[i] : root(region_, i);
    if (action_of_[r] == kNone) {
      action_of_[r] = std::uint32_t(out.size());
      out.push_back({a.label, a.primitive, a.bimanual(), 0, {}});
    }
    action_of_[i] = action_of_[r];  // a root's entry is its action; any other's (no root) too
  }
  rows_by(
      n, out.size(), [&](std::size_t i) { return action_of_[i]; }, action_start_, by_action_, fill_);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].size = action_start_[k + 1] - action_start_[k];
    members_.assign(by_action_.begin() + action_start_[k], by_action_.begin() + action_start_[k + 1]);
    keep_samples(ex, focus, out[k].samples);
  }
}

void group_actions(const Extraction& ex, const ActionParams& params, std::vector<Action>& out,
                   const Eigen::AlignedBox3d* focus) {
  ActionGrouper(params).group(ex, out, focus);
}

}  // namespace afford::affordance_hierarchy
