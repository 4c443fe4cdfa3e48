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

bool label_is_bimanual(const std::string& label) { return label.rfind("Bi-", 0) == 0; }

const EndEffectorReach* reach_of(const std::vector<EndEffectorReach>& stability,
                                 const std::string& end_effector) {
  for (const auto& s : stability) {
    if (s.end_effector == end_effector) return &s;
  }
  return nullptr;
}

// Why a task cannot be selected for whatever the hypotheses (empty when it can).
std::string task_fault(const Task& task, const SelectionParams& params) {
  const std::string at = "task '" + task.request_id + "': ";
  if (task.label.empty()) return at + "no affordance_label";
  for (const auto& e : task.end_effectors) {
    if (e != params.left_hand && e != params.right_hand)
      return at + "unknown end effector '" + e + "' (known: " + params.left_hand + ", " + params.right_hand +
             ")";
  }
  if (label_is_bimanual(task.label) && !task.end_effectors.empty() && task.end_effectors.size() != 2) {
    return at + task.label + " is bimanual and needs both hands, got " +
           std::to_string(task.end_effectors.size()) + " end effector(s)";
  }
  if (task.use_region && !(task.region_min.allFinite() && task.region_max.allFinite() &&
                           (task.region_min.array() <= task.region_max.array()).all())) {
    return at + "region_min " + point(task.region_min) + " is not below region_max " + point(task.region_max);
  }
  if (!(std::isfinite(params.hip_height) && std::isfinite(params.shoulder_height) &&
        params.hip_height <= params.shoulder_height && std::isfinite(params.height_falloff) &&
        params.height_falloff >= 0.0)) {
    return "selection: hip_height " + fixed(params.hip_height) + " must not exceed shoulder_height " +
           fixed(params.shoulder_height) + ", height_falloff " + fixed(params.height_falloff) +
           " must be >= 0";
  }
  return {};
}

// One place scored for the task.
struct Scored {
  std::size_t index, sample;
  double score, certainty, existence, stability, distance, body;
  std::vector<std::string> hands;
};

// The places that afford the task's label, in its region, reachable by the allowed hands, each
// scored; and what was seen on the way, for saying why none fits.
class PlaceScorer {
 public:
  PlaceScorer(const Task& task, const geometry::Pose3& X_WB, const SelectionParams& params,
              const std::vector<Tried>& tried)
      : task_(task),
        params_(params),
        tried_(tried),
        X_BW_(X_WB.inverse()),
        bimanual_(label_is_bimanual(task.label)),
        hands_(bimanual_ ? 2u : 1u),
        by_body_(std::find(params.body_height_labels.begin(), params.body_height_labels.end(), task.label) !=
                 params.body_height_labels.end()),
        allowed_(task.end_effectors.empty() ? std::vector<std::string>{params.left_hand, params.right_hand}
                                            : task.end_effectors) {}

  void scan(const std::vector<ReachableHypothesis>& hypotheses) {
    for (std::size_t i = 0; i < hypotheses.size(); ++i) {
      const auto& h = hypotheses[i];
      const Belief* belief = nullptr;
      for (const auto& b : h.beliefs) {
        ++labels_seen_[b.label];
        if (b.label == task_.label) belief = &b;
      }
      if (!belief) continue;
      if (h.samples.empty()) {
        if (was_tried(h.id) || h.end_effector_poses.size() < hands_ || near_tried(h.end_effector_poses))
          continue;
        ++with_label_;
        consider(i, 0, h.end_effector_poses, belief->certainty, belief->existence, h.stability);
        continue;
      }
      bool counted = false;
      for (std::size_t k = 0; k < h.samples.size(); ++k) {
        const Place& place = h.samples[k];
        if (place.end_effector_poses.size() < hands_ || near_tried(place.end_effector_poses)) continue;
        if (!counted) ++with_label_, counted = true;
        consider(i, k, place.end_effector_poses, place.certainty, belief->existence, place.stability);
      }
    }
  }

  const std::vector<Scored>& scored() const { return scored_; }

  // Why no place fits, when none does.
  Selection refusal(std::size_t hypotheses) const {
    if (with_label_ == 0) {
      std::vector<std::pair<std::size_t, std::string>> counts;
      for (const auto& [label, n] : labels_seen_) counts.emplace_back(n, label);
      std::sort(counts.rbegin(), counts.rend());
      std::string seen;
      for (std::size_t k = 0; k < counts.size() && k < 8; ++k) {
        seen += (seen.empty() ? "" : ", ") + counts[k].second + " " + std::to_string(counts[k].first);
      }
      return refuse(SelectionStatus::NoHypothesis, "no hypothesis affords '" + task_.label + "' among " +
                                                       std::to_string(hypotheses) + " reachable hypotheses" +
                                                       (tried_.empty() ? "" : " not yet tried") +
                                                       (seen.empty() ? "" : " (labels seen: " + seen + ")"));
    }
    if (in_region_ == 0) {
      return refuse(SelectionStatus::NoHypothesis, std::to_string(with_label_) + " hypotheses afford '" +
                                                       task_.label + "' but none lies inside the region " +
                                                       point(task_.region_min) + " .. " +
                                                       point(task_.region_max));
    }
    std::string hands;
    for (const auto& e :
         bimanual_ ? std::vector<std::string>{params_.left_hand, params_.right_hand} : allowed_)
      hands += (hands.empty() ? "" : bimanual_ ? " and " : " or ") + e;
    return refuse(SelectionStatus::NotReachable, std::to_string(in_region_) + " hypotheses afford '" +
                                                     task_.label + "' but none is reachable by " + hands +
                                                     " (best stability " + fixed(best_unreachable_, 3) + ")");
  }

 private:
  bool near_tried(const std::vector<geometry::Pose3>& poses) const {
    for (const auto& t : tried_) {
      if (!poses.empty() && (poses[0].translation() - t.position).norm() < params_.exclusion_radius)
        return true;
    }
    return false;
  }
  bool was_tried(std::uint64_t id) const {
    return std::any_of(tried_.begin(), tried_.end(), [&](const Tried& t) { return t.hypothesis_id == id; });
  }

  // One place: its poses, certainty and stability.
  void consider(std::size_t i, std::size_t sample, const std::vector<geometry::Pose3>& poses,
                double certainty, double existence, const std::vector<EndEffectorReach>& stability) {
    for (std::size_t k = 0; k < hands_ && task_.use_region; ++k) {
      const Eigen::Vector3d p = poses[k].translation();
      if (!((p.array() >= task_.region_min.array()).all() && (p.array() <= task_.region_max.array()).all()))
        return;
    }
    ++in_region_;
    Scored s{i, sample, 0.0, certainty, existence, 0.0, 0.0, 1.0, {}};
    if (!(bimanual_ ? reach_both(poses, stability, s) : reach_one(stability, s))) return;
    if (by_body_ && params_.height_falloff > 0.0) {
      for (std::size_t k = 0; k < hands_; ++k) {
        const double z = (X_BW_ * poses[k].translation()).z();
        const double d = std::max({0.0, params_.hip_height - z, z - params_.shoulder_height});
        s.body *= std::exp(-0.5 * d * d / (params_.height_falloff * params_.height_falloff));
      }
    }
    s.score = s.certainty * s.existence * s.stability * s.body;
    s.distance = (X_BW_ * poses[0].translation()).head<2>().norm();
    scored_.push_back(std::move(s));
  }

  // Both hands reach it: the weaker hand's stability, and the pose on the robot's left goes to
  // the left hand.
  bool reach_both(const std::vector<geometry::Pose3>& poses, const std::vector<EndEffectorReach>& stability,
                  Scored& s) {
    const EndEffectorReach* l = reach_of(stability, params_.left_hand);
    const EndEffectorReach* r = reach_of(stability, params_.right_hand);
    const double st = std::min(l ? l->stability : 0.0, r ? r->stability : 0.0);
    if (!(l && r && l->reachable && r->reachable)) {
      best_unreachable_ = std::max(best_unreachable_, st);
      return false;
    }
    s.stability = st;
    const bool first_left = (X_BW_ * poses[0].translation()).y() >= (X_BW_ * poses[1].translation()).y();
    s.hands = first_left ? std::vector<std::string>{params_.left_hand, params_.right_hand}
                         : std::vector<std::string>{params_.right_hand, params_.left_hand};
    return true;
  }

  // The allowed hand that reaches it most stably.
  bool reach_one(const std::vector<EndEffectorReach>& stability, Scored& s) {
    const EndEffectorReach* best = nullptr;
    for (const auto& e : allowed_) {
      const EndEffectorReach* r = reach_of(stability, e);
      if (!r) continue;
      if (!r->reachable) {
        best_unreachable_ = std::max(best_unreachable_, r->stability);
        continue;
      }
      if (!best || r->stability > best->stability) best = r;
    }
    if (!best) return false;
    s.stability = best->stability;
    s.hands = {best->end_effector};
    return true;
  }

  const Task& task_;
  const SelectionParams& params_;
  const std::vector<Tried>& tried_;
  const geometry::Pose3 X_BW_;
  const bool bimanual_;
  const std::size_t hands_;
  const bool by_body_;
  const std::vector<std::string> allowed_;
  std::map<std::string, std::size_t> labels_seen_;
  std::size_t with_label_ = 0, in_region_ = 0;
  double best_unreachable_ = 0.0;
  std::vector<Scored> scored_;
};

// The chosen place as a selection: its hypothesis, scores and the hands' targets.
Selection selected(const Scored& best, const std::vector<ReachableHypothesis>& hypotheses,
                   std::size_t candidates, const SelectionParams& params) {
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
  out.candidates = candidates;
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

}  // namespace

bool is_bimanual(const std::string& label) { return label_is_bimanual(label); }

Selection select(const std::vector<ReachableHypothesis>& hypotheses, const Task& task,
                 const geometry::Pose3& X_WB, const SelectionParams& params,
                 const std::vector<Tried>& tried) {
  if (std::string fault = task_fault(task, params); !fault.empty())
    return refuse(SelectionStatus::InvalidRequest, std::move(fault));
  PlaceScorer scorer(task, X_WB, params, tried);
  scorer.scan(hypotheses);
  const auto& scored = scorer.scored();
  if (scored.empty()) return scorer.refusal(hypotheses.size());
  // Ties (certainties often saturate at 1) go to the hotspot, then the nearest, then the smaller
  // id, then the earlier sample.
  const auto better = [&](const Scored& a, const Scored& b) {
    if (a.score != b.score) return a.score > b.score;
    const bool ha = hypotheses[a.index].hotspot, hb = hypotheses[b.index].hotspot;
    if (ha != hb) return ha;
    if (a.distance != b.distance) return a.distance < b.distance;
    if (hypotheses[a.index].id != hypotheses[b.index].id)
      return hypotheses[a.index].id < hypotheses[b.index].id;
    return a.sample < b.sample;
  };
  return selected(*std::min_element(scored.begin(), scored.end(), better), hypotheses, scored.size(), params);
}

}  // namespace afford::execution_planning
