#include "afford/affordance_hierarchy/affordance_messages.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "afford/common/error.hpp"
#include "afford/dds/conversions.hpp"

namespace afford::affordance_hierarchy {

void append_msgs(const Extraction& in, const std::vector<std::uint32_t>& primitive_ids, std::uint8_t source,
                 const std::string& embodiment, std::vector<afford_msgs::msg::Affordance>& out) {
  out.reserve(out.size() + in.affordances.size());
  for (const auto& a : in.affordances) {
    afford_msgs::msg::Affordance m;
    m.label(in.label(a));
    m.source(source);
    m.embodiment(embodiment);
    const std::uint32_t id = a.primitive < primitive_ids.size() ? primitive_ids[a.primitive] : a.primitive;
    m.primitive_ids().push_back(id);
    m.end_effector_poses().resize(a.bimanual() ? 2 : 1);
    dds::to_msg(in.e1(a), m.end_effector_poses()[0]);
    if (a.bimanual()) {
      m.primitive_ids().push_back(id);  // both hands on the same primitive (Theta(p, e1, e2))
      dds::to_msg(in.e2(a), m.end_effector_poses()[1]);
    }
    m.certainty(a.certainty);
    out.push_back(std::move(m));
  }
}

std::size_t keep_most_certain_per_label(std::vector<afford_msgs::msg::Affordance>& affordances, std::size_t max) {
  if (max == 0 || affordances.size() <= max) return 0;
  // Per (source, label), in order of first appearance: its indices, most certain first.
  std::map<std::pair<std::uint8_t, std::string>, std::size_t> group_of;
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < affordances.size(); ++i) {
    const auto key = std::make_pair(affordances[i].source(), affordances[i].label());
    auto it = group_of.find(key);
    if (it == group_of.end()) it = group_of.emplace(key, groups.size()).first, groups.emplace_back();
    groups[it->second].push_back(i);
  }
  for (auto& g : groups) {
    std::stable_sort(g.begin(), g.end(), [&](std::size_t a, std::size_t b) {
      return affordances[a].certainty() > affordances[b].certainty();
    });
  }
  // Round robin over the groups, rank by rank.
  std::vector<char> keep(affordances.size(), 0);
  std::size_t kept = 0;
  for (std::size_t rank = 0; kept < max; ++rank) {
    bool any = false;
    for (const auto& g : groups) {
      if (rank >= g.size() || kept == max) continue;
      keep[g[rank]] = 1, ++kept, any = true;
    }
    if (!any) break;
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < affordances.size(); ++i) {
    if (keep[i]) {
      if (w != i) affordances[w] = std::move(affordances[i]);
      ++w;
    }
  }
  const std::size_t dropped = affordances.size() - w;
  affordances.resize(w);
  return dropped;
}

PatchObservation from_msg(const afford_msgs::msg::SurfacePatch& in) {
  const std::string at = "SurfacePatch " + std::to_string(in.id()) + ": ";
  PatchObservation p;
  p.id = in.id();
  try {
    p.local_curvature_frame = dds::from_msg(in.local_curvature_frame());
  } catch (const InvalidInput& e) {
    throw InvalidInput(at + "local_curvature_frame: " + e.what());
  }
  p.normal = Eigen::Vector3d(in.normal().x(), in.normal().y(), in.normal().z());
  if (!p.normal.allFinite() || p.normal.norm() < 1e-9) throw InvalidInput(at + "normal is not a finite non-zero vector");
  p.normal.normalize();
  p.kappa_min = in.curvature_min();
  p.kappa_max = in.curvature_max();
  p.area = in.area();
  p.radius = in.radius();
  for (const auto& [name, value] : {std::pair<const char*, double>{"curvature_min", p.kappa_min},
                                    {"curvature_max", p.kappa_max}, {"area", p.area}, {"radius", p.radius}}) {
    if (!std::isfinite(value)) throw InvalidInput(at + name + " is not finite");
  }
  if (p.area < 0.0 || p.radius < 0.0) throw InvalidInput(at + "area and radius must be >= 0");
  p.primitive_id = in.primitive_id();
  return p;
}

}  // namespace afford::affordance_hierarchy
