#include "afford/affordance_hierarchy/affordance_messages.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "afford/common/error.hpp"
#include "afford/dds/affordance_array.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::affordance_hierarchy {

namespace {

void to_msg(const Extraction& in, const Extraction::Affordance& a,
            const std::vector<std::uint32_t>& primitive_ids, std::uint8_t source, std::size_t key_offset,
            dds::AffordancePoseTable& poses, afford_msgs::msg::Affordance& m) {
  m.label(in.label(a));
  m.source(source);
  const std::uint32_t id = a.primitive < primitive_ids.size() ? primitive_ids[a.primitive] : a.primitive;
  m.primitive_ids().push_back(id);
  m.pose_indices().push_back(poses.index(key_offset + a.e1, in.e1(a)));
  if (a.bimanual()) {
    m.primitive_ids().push_back(id);  // both hands on the same primitive (Theta(p, e1, e2))
    m.pose_indices().push_back(poses.index(key_offset + a.e2, in.e2(a)));
  }
  m.certainty(a.certainty);
}

// Items 0..n-1 in groups (`group[i]` < groups) with certainties: sets `keep[i]` for at most `max`
// of them (all when max == 0 or n <= max). What a round robin over the groups keeps, in order of
// their first item, rank by rank, each group's ranks most certain first (ties: the earlier item
// first); so a group with fewer than its share leaves the rest to the others. Computed as each
// group's quota, then its quota of most certain items, in O(n) instead of sorting.
void keep_fair_share(const std::vector<std::uint32_t>& group, std::size_t groups,
                     const std::vector<double>& certainty, std::size_t max, std::vector<char>& keep) {
  const std::size_t n = group.size();
  keep.assign(n, max == 0 || n <= max ? 1 : 0);
  if (max == 0 || n <= max) return;
  constexpr std::size_t kUnseen = ~std::size_t(0);
  std::vector<std::size_t> place(groups, kUnseen);  // group id -> its place in order of first appearance
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t& p = place.at(group[i]);
    if (p == kUnseen) p = members.size(), members.emplace_back();
    members[p].push_back(i);
  }
  // Full rounds: the largest level L with sum(min(size, L)) <= max; then one more item for each of
  // the first groups (in order) with more than L, while the maximum allows.
  const auto taken_at = [&](std::size_t level) {
    std::size_t sum = 0;
    for (const auto& m : members) sum += std::min(m.size(), level);
    return sum;
  };
  std::size_t lo = 0, hi = max;  // taken_at(lo) <= max; n > max, so some level gives more than max
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo + 1) / 2;
    if (taken_at(mid) <= max)
      lo = mid;
    else
      hi = mid - 1;
  }
  std::size_t left = max - taken_at(lo);
  const auto more_certain = [&](std::size_t a, std::size_t b) {
    return certainty[a] > certainty[b] || (certainty[a] == certainty[b] && a < b);
  };
  for (auto& m : members) {
    std::size_t quota = std::min(m.size(), lo);
    if (m.size() > lo && left > 0) ++quota, --left;
    if (quota < m.size())
      std::nth_element(m.begin(), m.begin() + std::ptrdiff_t(quota), m.end(), more_certain);
    for (std::size_t k = 0; k < quota; ++k) keep[m[k]] = 1;
  }
}

// Which candidates a message of at most `max` keeps: every label's fair share; with `priority`
// (those the filter picks), every picked one first, then the rest's fair share of what is left
// (or, when the picked ones alone fill it, their most certain).
void choose_kept(const std::vector<std::uint32_t>& group, std::size_t groups,
                 const std::vector<double>& certainty, std::vector<std::size_t>& priority,
                 const std::vector<std::size_t>& rest, std::size_t max, std::vector<char>& keep) {
  if (priority.empty() || max == 0 || group.size() <= max) {
    keep_fair_share(group, groups, certainty, max, keep);
    return;
  }
  keep.assign(group.size(), 0);
  if (priority.size() >= max) {
    std::nth_element(priority.begin(), priority.begin() + std::ptrdiff_t(max), priority.end(),
                     [&](std::size_t a, std::size_t b) {
                       return certainty[a] > certainty[b] || (certainty[a] == certainty[b] && a < b);
                     });
    for (std::size_t k = 0; k < max; ++k) keep[priority[k]] = 1;
    return;
  }
  std::vector<std::uint32_t> rest_group(rest.size());
  std::vector<double> rest_certainty(rest.size());
  for (std::size_t k = 0; k < rest.size(); ++k)
    rest_group[k] = group[rest[k]], rest_certainty[k] = certainty[rest[k]];
  std::vector<char> rest_keep;
  keep_fair_share(rest_group, groups, rest_certainty, max - priority.size(), rest_keep);
  for (const std::size_t i : priority) keep[i] = 1;
  for (std::size_t k = 0; k < rest.size(); ++k) keep[rest[k]] = rest_keep[k];
}

}  // namespace

std::size_t to_msg(const std::vector<SourceExtraction>& sources, const std::string& embodiment,
                   std::size_t max, afford_msgs::msg::AffordanceArray& array, const AffordanceFilter& first) {
  // Group ids: one per distinct (source, label), whichever extraction and label index it comes by.
  std::map<std::pair<std::uint8_t, std::string>, std::uint32_t> group_of;
  std::vector<std::uint32_t> group;
  std::vector<double> certainty;
  std::vector<std::size_t> priority, rest;  // indices of the affordances `first` picks, and the others
  // The candidates: per source its affordances, or its actions' kept samples, with the action's
  // number (0: none).
  struct Item {
    std::uint32_t source, affordance, action;
  };
  std::vector<Item> items;
  std::uint32_t actions = 0;
  for (std::uint32_t k = 0; k < sources.size(); ++k) {
    const auto& s = sources[k];
    std::vector<std::uint32_t> of_label(s.extraction->labels.size());
    for (std::size_t l = 0; l < of_label.size(); ++l) {
      const auto key = std::make_pair(s.source, s.extraction->labels[l]);
      of_label[l] = group_of.emplace(key, std::uint32_t(group_of.size())).first->second;
    }
    const auto add = [&](std::uint32_t i, std::uint32_t action) {
      const Extraction::Affordance& a = s.extraction->affordances[i];
      (first && first(*s.extraction, a) ? priority : rest).push_back(group.size());
      group.push_back(of_label.at(a.label));
      certainty.push_back(a.certainty);
      items.push_back({k, i, action});
    };
    if (s.actions != nullptr) {
      for (const Action& action : *s.actions) {
        ++actions;
        for (std::uint32_t i : action.samples) add(i, actions);
      }
    } else {
      for (std::uint32_t i = 0; i < s.extraction->affordances.size(); ++i) add(i, 0);
    }
  }
  std::vector<char> keep;
  choose_kept(group, group_of.size(), certainty, priority, rest, max, keep);
  const auto kept = std::size_t(std::count(keep.begin(), keep.end(), char(1)));
  array.embodiment(embodiment);
  auto& out = array.affordances();
  out.clear();
  out.reserve(kept);
  // One pose table over every source: source k's pose j is key offset_k + j.
  std::size_t keys = 0;
  std::vector<std::size_t> offset(sources.size());
  for (std::size_t k = 0; k < sources.size(); ++k)
    offset[k] = keys, keys += sources[k].extraction->poses.size();
  thread_local dds::AffordancePoseTable table;  // its index buffer reused frame after frame
  table.reset(array, keys);
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (!keep[i]) continue;
    const SourceExtraction& s = sources[items[i].source];
    out.emplace_back();
    to_msg(*s.extraction, s.extraction->affordances[items[i].affordance], *s.ids, s.source,
           offset[items[i].source], table, out.back());
    out.back().action(items[i].action);
  }
  return group.size() - kept;
}

}  // namespace afford::affordance_hierarchy
