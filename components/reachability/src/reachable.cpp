#include "afford/reachability/reachable.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "afford/common/error.hpp"

namespace afford::reachability {
namespace {
// atan2 to within 1e-5 rad (a minimax polynomial on [0, 1] and the octant's symmetries): eq. 12's
// search only needs the 0.75 rad bin an angle falls in, and the library call dominated it.
inline double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = std::max(ax, ay), lo = std::min(ax, ay);
  if (hi == 0.0) return 0.0;
  const double a = lo / hi, s = a * a;
  double r = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  if (ay > ax) r = M_PI_2 - r;
  if (x < 0) r = M_PI - r;
  return y < 0 ? -r : r;
}
}  // namespace

ReachabilityScorer::ReachabilityScorer(std::vector<EndEffectorMap> maps, ReachabilityParams params)
    : maps_(std::move(maps)), params_(std::move(params)) {
  require_input(params_.orientation_samples >= 1 && params_.orientation_samples <= 360,
                "reachability: orientation_samples must be in [1, 360], got " +
                    std::to_string(params_.orientation_samples));
  require_input(std::isfinite(params_.stability_threshold) && params_.stability_threshold >= 0.0 &&
                    params_.stability_threshold < 1.0,
                "reachability: stability_threshold (sigma) must be in [0, 1), got " +
                    std::to_string(params_.stability_threshold));
  for (std::size_t i = 0; i < maps_.size(); ++i) {
    require_input(maps_[i].map != nullptr, "reachability: end effector '" + maps_[i].name + "' has no map");
    for (std::size_t j = 0; j < i; ++j)
      require_input(maps_[j].name != maps_[i].name,
                    "reachability: end effector '" + maps_[i].name + "' twice");
  }
  for (int k = 0; k < params_.orientation_samples; ++k) {
    const double angle = 2.0 * M_PI * k / params_.orientation_samples;
    rotations_x_.push_back(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix());
    rotations_z_.push_back(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix());
    angles_.push_back(angle);
    cos_.push_back(std::cos(angle));
    sin_.push_back(std::sin(angle));
  }
}

const EndEffectorMap* ReachabilityScorer::find(const std::string& name) const {
  for (const auto& m : maps_)
    if (m.name == name) return &m;
  return nullptr;
}

bool ReachabilityScorer::applies(const EndEffectorMap& map, const std::string& label) const {
  for (const auto& l : map.labels)
    if (l == label || (l == "*" && !is_bimanual(label))) return true;
  return false;
}

EndEffectorScore ReachabilityScorer::score_pose(const EndEffectorMap& em, const geometry::Pose3& X_BE,
                                                const std::string& label) const {
  EndEffectorScore out;
  out.end_effector = em.name;
  out.best_pose_B = X_BE;
  const StabilityMap& map = *em.map;
  const Eigen::Vector3d& p = X_BE.translation();
  const std::int64_t first = map.position_cell_of(p);
  if (first < 0 || map.voxel_best(p) <= 0.0) return out;  // nothing reaches this voxel
  const Eigen::Matrix3d R = X_BE.rotation().toRotationMatrix();
  const bool fixed = std::find(params_.fixed_labels.begin(), params_.fixed_labels.end(), label) !=
                     params_.fixed_labels.end();
  const bool about_z = std::find(params_.z_free_labels.begin(), params_.z_free_labels.end(), label) !=
                       params_.z_free_labels.end();
  const auto& turns = about_z ? rotations_z_ : rotations_x_;
  const std::uint8_t ceiling = static_cast<std::uint8_t>(std::lround(map.voxel_best(p) * 255.0));
  std::uint8_t best = 0;
  std::int64_t best_cell = -1;
  std::size_t best_k = 0;
  const std::size_t count = fixed ? 1 : turns.size();
  // Eq. 12: R in Omega_(p,h) = R_h Rot_axis(theta), the affordance's axis kept. Only the angles
  // are needed: turning about x keeps R's first column, so pitch and yaw stay and roll grows by
  // theta; turning about z keeps the third, so only the entries below change.
  const Eigen::Vector3d rpy = roll_pitch_yaw(R);
  for (std::size_t k = 0; k < count && best < ceiling; ++k) {
    std::int64_t cell;
    if (!about_z) {
      cell = map.orientation_cell_rpy(first, rpy[0] + angles_[k], rpy[1], rpy[2]);
    } else {
      const double c = cos_[k], s = sin_[k];
      const double r00 = c * R(0, 0) + s * R(0, 1), r10 = c * R(1, 0) + s * R(1, 1),
                   r20 = c * R(2, 0) + s * R(2, 1);
      const double r21 = -s * R(2, 0) + c * R(2, 1);
      // asin(-r20) as atan2(-r20, cos pitch), with cos pitch = |(r00, r10)| >= 0.
      cell =
          map.orientation_cell_rpy(first, fast_atan2(r21, R(2, 2)),
                                   fast_atan2(-r20, std::sqrt(r00 * r00 + r10 * r10)), fast_atan2(r10, r00));
    }
    const std::uint8_t value = map.raw_stability(cell);
    if (value > best) {
      best = value;
      best_cell = cell;
      best_k = k;
    }
  }
  if (best_cell < 0) return out;
  out.stability = StabilityMap::dequantize(best);
  out.manipulability =
      StabilityMap::dequantize(map.raw_manipulability(best_cell)) * map.header().manipulability_scale;
  out.reachable = out.stability > params_.stability_threshold;
  out.best_pose_B = geometry::Pose3(Eigen::Matrix3d(R * turns[best_k]), p);
  return out;
}

double ReachabilityScorer::score_poses(const std::vector<geometry::Pose3>& X_WE, const std::string& label,
                                       const geometry::Pose3& X_BW,
                                       std::vector<EndEffectorScore>& scores) const {
  scores.clear();
  if (X_WE.empty()) return 0.0;
  if (is_bimanual(label)) {
    // Both hands must reach: try both assignments of the two poses, keep the better weaker hand.
    const EndEffectorMap* left = find(params_.left_hand);
    const EndEffectorMap* right = find(params_.right_hand);
    if (!left || !right || X_WE.size() < 2) return 0.0;
    const geometry::Pose3 a = X_BW * X_WE[0], b = X_BW * X_WE[1];
    EndEffectorScore la = score_pose(*left, a, label), rb = score_pose(*right, b, label);
    EndEffectorScore lb = score_pose(*left, b, label), ra = score_pose(*right, a, label);
    const double first = std::min(la.stability, rb.stability), second = std::min(lb.stability, ra.stability);
    scores = first >= second ? std::vector<EndEffectorScore>{la, rb} : std::vector<EndEffectorScore>{lb, ra};
    return std::max(first, second);
  }
  const geometry::Pose3 X_BE = X_BW * X_WE[0];
  double stability = 0.0;
  for (const auto& em : maps_) {
    if (!applies(em, label)) continue;
    scores.push_back(score_pose(em, X_BE, label));
    stability = std::max(stability, scores.back().stability);
  }
  return stability;
}

std::vector<ScoredCandidate> ReachabilityScorer::score(const std::vector<Candidate>& candidates,
                                                       const geometry::Pose3& X_WB) const {
  const geometry::Pose3 X_BW = X_WB.inverse();
  std::vector<ScoredCandidate> out(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    ScoredCandidate& s = out[i];
    if (c.samples.empty()) {
      s.stability = score_poses(c.end_effector_poses, c.label, X_BW, s.scores);
    } else {
      // An action: eq. 12 at each of its samples; the hypothesis is as stable as its best.
      s.sample_scores.resize(c.samples.size());
      s.sample_stability.resize(c.samples.size());
      for (std::size_t k = 0; k < c.samples.size(); ++k) {
        s.sample_stability[k] = score_poses(c.samples[k], c.label, X_BW, s.sample_scores[k]);
        if (s.sample_stability[k] > s.sample_stability[s.best_sample]) s.best_sample = k;
      }
      s.stability = s.sample_stability[s.best_sample];
      s.scores = s.sample_scores[s.best_sample];
    }
    s.reachable = s.stability > params_.stability_threshold;  // eq. 13
    s.hotspot_score = s.stability;
  }
  // Eq. 14: per primitive and label, the most stable reachable hypothesis is the hotspot.
  std::map<std::pair<std::uint32_t, std::string>, std::size_t> best;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!out[i].reachable) continue;
    const auto key = std::make_pair(candidates[i].primitive, candidates[i].label);
    const auto it = best.find(key);
    if (it == best.end() || out[i].stability > out[it->second].stability) best[key] = i;
  }
  for (const auto& [key, index] : best) out[index].hotspot = true;
  return out;
}

Candidate candidate_of(const domain::HypothesisView& h) {
  Candidate c;
  c.id = h.id;
  c.end_effector_poses = h.end_effector_poses;
  for (const auto& place : h.samples) c.samples.push_back(place.end_effector_poses);
  c.primitive = h.primitive_ids.empty() ? 0u : h.primitive_ids[0];
  double best = -1.0;
  for (const auto& belief : h.beliefs) {
    const double score = belief.existence * belief.certainty;
    if (score > best) {
      best = score;
      c.label = belief.label;
    }
  }
  require_input(!c.label.empty(), "hypothesis " + std::to_string(h.id) + ": affordances is empty");
  return c;
}

}  // namespace afford::reachability
