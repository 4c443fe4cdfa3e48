#include "afford/execution_planning/selection.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace afford::execution_planning {
namespace {

std::string fixed(double v, int digits = 2) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

std::string point(const Eigen::Vector3d& p) {
  return "(" + fixed(p.x()) + ", " + fixed(p.y()) + ", " + fixed(p.z()) + ")";
}

Selection refuse(SelectionStatus status, std::string reason) {
  Selection s;
  s.status = status;
  s.reason = std::move(reason);
  return s;
}

const EndEffectorReach* reach_of(const std::vector<EndEffectorReach>& stability,
                                 const std::string& end_effector) {
  for (const auto& s : stability) {
    if (s.end_effector == end_effector) return &s;
  }
  return nullptr;
}

}  // namespace

bool is_bimanual(const std::string& label) { return label.rfind("Bi-", 0) == 0; }

Selection select(const std::vector<ReachableHypothesis>& hypotheses, const Task& task,
                 const geometry::Pose3& X_WB, const SelectionParams& params,
                 const std::vector<Tried>& tried) {
  // The task itself.
  if (task.label.empty())
    return refuse(SelectionStatus::InvalidRequest, "task '" + task.request_id + "': no affordance_label");
  const bool bimanual = is_bimanual(task.label);
  for (const auto& e : task.end_effectors) {
    if (e != params.left_hand && e != params.right_hand) {
      return refuse(SelectionStatus::InvalidRequest,
                    "task '" + task.request_id + "': unknown end effector '" + e +
                        "' (known: " + params.left_hand + ", " + params.right_hand + ")");
    }
  }
  if (bimanual && !task.end_effectors.empty() && task.end_effectors.size() != 2) {
    return refuse(SelectionStatus::InvalidRequest, "task '" + task.request_id + "': " + task.label +
                                                       " is bimanual and needs both hands, got " +
                                                       std::to_string(task.end_effectors.size()) +
                                                       " end effector(s)");
  }
  if (task.use_region && !(task.region_min.allFinite() && task.region_max.allFinite() &&
                           (task.region_min.array() <= task.region_max.array()).all())) {
    return refuse(SelectionStatus::InvalidRequest, "task '" + task.request_id + "': region_min " +
                                                       point(task.region_min) + " is not below region_max " +
                                                       point(task.region_max));
  }
  if (!(std::isfinite(params.hip_height) && std::isfinite(params.shoulder_height) &&
        params.hip_height <= params.shoulder_height && std::isfinite(params.height_falloff) &&
        params.height_falloff >= 0.0)) {
    return refuse(SelectionStatus::InvalidRequest, "selection: hip_height " + fixed(params.hip_height) +
                                                       " must not exceed shoulder_height " +
                                                       fixed(params.shoulder_height) + ", height_falloff " +
                                                       fixed(params.height_falloff) + " must be >= 0");
  }
  const bool by_body = std::find(params.body_height_labels.begin(), params.body_height_labels.end(),
                                 task.label) != params.body_height_labels.end();
  std::vector<std::string> allowed = task.end_effectors;
  if (allowed.empty()) allowed = {params.left_hand, params.right_hand};

  // The places that afford the label, in the region, reachable by the allowed hands.
  std::map<std::string, std::size_t> labels_seen;
  std::size_t with_label = 0, in_region = 0;
  double best_unreachable = 0.0;
  struct Scored {
    std::size_t index, sample;
    double score, certainty, existence, stability, distance, body;
    std::vector<std::string> hands;
  };
  std::vector<Scored> scored;
  const geometry::Pose3 X_BW = X_WB.inverse();
  const auto near_tried = [&](const std::vector<geometry::Pose3>& poses) {
    for (const auto& t : tried) {
      if (!poses.empty() && (poses[0].translation() - t.position).norm() < params.exclusion_radius)
        return true;
    }
    return false;
  };
  const auto was_tried = [&](std::uint64_t id) {
    return std::any_of(tried.begin(), tried.end(), [&](const Tried& t) { return t.hypothesis_id == id; });
  };
  // One place: its poses, certainty and stability.
  const auto consider = [&](std::size_t i, std::size_t sample, const std::vector<geometry::Pose3>& poses,
                            double certainty, double existence,
                            const std::vector<EndEffectorReach>& stability) {
    bool inside = true;
    for (std::size_t k = 0; k < (bimanual ? 2u : 1u) && task.use_region; ++k) {
      const Eigen::Vector3d p = poses[k].translation();
      inside &= (p.array() >= task.region_min.array()).all() && (p.array() <= task.region_max.array()).all();
    }
    if (!inside) return;
    ++in_region;
    Scored s{i, sample, 0.0, certainty, existence, 0.0, 0.0, 1.0, {}};
    if (bimanual) {
      const EndEffectorReach* l = reach_of(stability, params.left_hand);
      const EndEffectorReach* r = reach_of(stability, params.right_hand);
      const double st = std::min(l ? l->stability : 0.0, r ? r->stability : 0.0);
      if (!(l && r && l->reachable && r->reachable)) {
        best_unreachable = std::max(best_unreachable, st);
        return;
      }
      s.stability = st;
      // The pose on the robot's left goes to the left hand.
      const bool first_left = (X_BW * poses[0].translation()).y() >= (X_BW * poses[1].translation()).y();
      s.hands = first_left ? std::vector<std::string>{params.left_hand, params.right_hand}
                           : std::vector<std::string>{params.right_hand, params.left_hand};
    } else {
      const EndEffectorReach* best = nullptr;
      for (const auto& e : allowed) {
        const EndEffectorReach* r = reach_of(stability, e);
        if (!r) continue;
        if (!r->reachable) {
          best_unreachable = std::max(best_unreachable, r->stability);
          continue;
        }
        if (!best || r->stability > best->stability) best = r;
      }
      if (!best) return;
      s.stability = best->stability;
      s.hands = {best->end_effector};
    }
    if (by_body && params.height_falloff > 0.0) {
      for (std::size_t k = 0; k < (bimanual ? 2u : 1u); ++k) {
        const double z = (X_BW * poses[k].translation()).z();
        const double d = std::max({0.0, params.hip_height - z, z - params.shoulder_height});
        s.body *= std::exp(-0.5 * d * d / (params.height_falloff * params.height_falloff));
      }
    }
    s.score = s.certainty * s.existence * s.stability * s.body;
    s.distance = (X_BW * poses[0].translation()).head<2>().norm();
    scored.push_back(std::move(s));
  };
  const std::size_t hands = bimanual ? 2u : 1u;
  for (std::size_t i = 0; i < hypotheses.size(); ++i) {
    const auto& h = hypotheses[i];
    const Belief* belief = nullptr;
    for (const auto& b : h.beliefs) {
      ++labels_seen[b.label];
      if (b.label == task.label) belief = &b;
    }
    if (!belief) continue;
    if (h.samples.empty()) {
      if (was_tried(h.id) || h.end_effector_poses.size() < hands || near_tried(h.end_effector_poses))
        continue;
      ++with_label;
      consider(i, 0, h.end_effector_poses, belief->certainty, belief->existence, h.stability);
      continue;
    }
    bool counted = false;
    for (std::size_t k = 0; k < h.samples.size(); ++k) {
      const Place& place = h.samples[k];
      if (place.end_effector_poses.size() < hands || near_tried(place.end_effector_poses)) continue;
      if (!counted) ++with_label, counted = true;
      consider(i, k, place.end_effector_poses, place.certainty, belief->existence, place.stability);
    }
  }

  if (with_label == 0) {
    std::vector<std::pair<std::size_t, std::string>> counts;
    for (const auto& [label, n] : labels_seen) counts.emplace_back(n, label);
    std::sort(counts.rbegin(), counts.rend());
    std::string seen;
    for (std::size_t k = 0; k < counts.size() && k < 8; ++k) {
      seen += (seen.empty() ? "" : ", ") + counts[k].second + " " + std::to_string(counts[k].first);
    }
    return refuse(SelectionStatus::NoHypothesis,
                  "no hypothesis affords '" + task.label + "' among " + std::to_string(hypotheses.size()) +
                      " reachable hypotheses" + (tried.empty() ? "" : " not yet tried") +
                      (seen.empty() ? "" : " (labels seen: " + seen + ")"));
  }
  if (in_region == 0) {
    return refuse(SelectionStatus::NoHypothesis, std::to_string(with_label) + " hypotheses afford '" +
                                                     task.label + "' but none lies inside the region " +
                                                     point(task.region_min) + " .. " +
                                                     point(task.region_max));
  }
  if (scored.empty()) {
    std::string hands;
    for (const auto& e : bimanual ? std::vector<std::string>{params.left_hand, params.right_hand} : allowed)
      hands += (hands.empty() ? "" : bimanual ? " and " : " or ") + e;
    return refuse(SelectionStatus::NotReachable, std::to_string(in_region) + " hypotheses afford '" +
                                                     task.label + "' but none is reachable by " + hands +
                                                     " (best stability " + fixed(best_unreachable, 3) + ")");
  }
  const auto better = [&](const Scored& a, const Scored& b) {
    if (a.score != b.score) return a.score > b.score;
    const bool ha = hypotheses[a.index].hotspot, hb = hypotheses[b.index].hotspot;
    if (ha != hb) return ha;
    if (a.distance != b.distance) return a.distance < b.distance;
    if (hypotheses[a.index].id != hypotheses[b.index].id)
      return hypotheses[a.index].id < hypotheses[b.index].id;
    return a.sample < b.sample;
  };
  const Scored& best = *std::min_element(scored.begin(), scored.end(), better);
  const auto& h = hypotheses[best.index];
  Selection out;
  out.status = SelectionStatus::Selected;
  out.index = best.index;
  out.hypothesis_id = h.id;
  out.sample = best.sample;
  out.score = best.score;
  out.certainty = best.certainty;
  out.existence = best.existence;
  out.stability = best.stability;
  out.body = best.body;
  out.candidates = scored.size();
  out.contact_primitive_ids = h.primitive_ids;
  for (std::size_t k = 0; k < best.hands.size(); ++k) {
    const geometry::Pose3& grasp =
        h.samples.empty() ? h.end_effector_poses[k] : h.samples[best.sample].end_effector_poses[k];
    const geometry::Pose3 back(Eigen::Quaterniond::Identity(),
                               Eigen::Vector3d(0, 0, -params.pre_grasp_distance));
    out.targets.push_back({best.hands[k], grasp * back, grasp});
  }
  return out;
}

}  // namespace afford::execution_planning
