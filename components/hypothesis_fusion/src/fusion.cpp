#include "afford/hypothesis_fusion/fusion.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <fmt/format.h>

namespace afford::hypothesis_fusion {
namespace {

// nanoflann's view of the observations' positions.
struct PointSet {
  const std::vector<Eigen::Vector3d>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][int(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointSet>, PointSet,
                                                   3, std::uint32_t>;

Matrix6d diagonal(double rotation_variance, double position_variance) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(rotation_variance), Eigen::Vector3d::Constant(position_variance);
  return d.asDiagonal();
}

void require_in(double value, double lo, double hi, const char* name) {
  require_input(std::isfinite(value) && value >= lo && value <= hi,
                std::string("hypothesis_fusion: ") + name + " = " + std::to_string(value) + " is not in [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// An observation is of a hypothesis's action only when it observes one of its labels; one that
// affords nothing (a patch) shows only that its region was seen, and may be of any.
bool same_action(const Hypothesis& h, const ActionObservation& o) {
  if (o.affordances.empty()) return true;
  for (const auto& a : o.affordances) {
    if (h.belief(a.label)) return true;
  }
  return false;
}

constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kBall = 4.0 * M_PI / 3.0;  // volume of the unit ball in R^3

}  // namespace

bool CameraModel::sees(const Pose3& X_WC, const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  if (!(p_C.z() >= min_depth && p_C.z() <= max_depth)) return false;
  const double u = fx * p_C.x() / p_C.z() + cx, v = fy * p_C.y() / p_C.z() + cy;
  return u >= border - 0.5 && u < double(width) - 0.5 - border && v >= border - 0.5 &&
         v < double(height) - 0.5 - border;
}

void FusionParams::validate() const {
  const double inf = std::numeric_limits<double>::max();
  require_in(initial_sigma_position, 1e-9, inf, "initial_sigma_position");
  require_in(initial_sigma_rotation, 1e-9, M_PI, "initial_sigma_rotation");
  require_in(measurement_sigma_position, 1e-9, inf, "measurement_sigma_position");
  require_in(measurement_sigma_rotation, 1e-9, M_PI, "measurement_sigma_rotation");
  require_in(measurement_depth_coefficient, 0.0, inf, "measurement_depth_coefficient");
  require_in(process_sigma_position, 0.0, inf, "process_sigma_position");
  require_in(process_sigma_rotation, 0.0, M_PI, "process_sigma_rotation");
  require_in(max_dt, 0.0, inf, "max_dt");
  require_in(ukf_alpha, 1e-9, 1.0, "ukf_alpha");
  require_in(position_gate, 1e-9, inf, "position_gate");
  require_in(orientation_gate, 1e-9, inf, "orientation_gate");
  require_in(removal_threshold, 0.0, 1.0, "removal_threshold");
  require_input(confirm_region_observations >= 1,
                "hypothesis_fusion: confirm_region_observations must be at least 1");
  require_in(visibility_radius, 0.0, inf, "visibility_radius");
  require_in(extent_noise, 0.0, 10.0, "extent_noise");
  require_in(existence.a11, 0.0, 1.0, "existence.a11");
  require_in(existence.b22, 0.0, 1.0, "existence.b22");
  require_in(existence.detection_probability, 0.0, 1.0, "existence.detection_probability");
  require_input(camera.width > 0 && camera.height > 0,
                "hypothesis_fusion: camera.width and camera.height must be positive");
  require_in(camera.fx, 1e-9, inf, "camera.fx");
  require_in(camera.fy, 1e-9, inf, "camera.fy");
  require_in(camera.min_depth, 0.0, inf, "camera.min_depth");
  require_in(camera.max_depth, camera.min_depth, inf, "camera.max_depth");
}

double Hypothesis::existence() const {
  double e = 0.0;
  for (const auto& b : beliefs) e = std::max(e, b.existence.probability());
  return e;
}

const AffordanceBelief* Hypothesis::belief(const std::string& label) const {
  for (const auto& b : beliefs) {
    if (b.label == label) return &b;
  }
  return nullptr;
}

Fusion::Fusion(const FusionParams& params) : params_(params) {
  params_.validate();
  r_ = diagonal(std::pow(params_.measurement_sigma_rotation, 2),
                std::pow(params_.measurement_sigma_position, 2));
  p0_ = diagonal(std::pow(params_.initial_sigma_rotation, 2), std::pow(params_.initial_sigma_position, 2));
  q_rate_ << Eigen::Vector3d::Constant(std::pow(params_.process_sigma_rotation, 2)),
      Eigen::Vector3d::Constant(std::pow(params_.process_sigma_position, 2));
}

Matrix6d Fusion::measurement_noise(const Eigen::Vector3d& p_W, const std::optional<Pose3>& X_WC) const {
  if (!X_WC || params_.measurement_depth_coefficient <= 0.0) return r_;
  const double z = std::max(0.0, (X_WC->inverse() * p_W).z());
  const double lateral = params_.measurement_sigma_position;
  const double depth = lateral + params_.measurement_depth_coefficient * z * z;
  const Eigen::Matrix3d r_wc = X_WC->rotation_matrix();
  Matrix6d r = r_;
  r.bottomRightCorner<3, 3>() =
      r_wc * Eigen::Vector3d(lateral * lateral, lateral * lateral, depth * depth).asDiagonal() *
      r_wc.transpose();
  return r;
}

struct Fusion::Frame {
  Frame(double time, const std::vector<ActionObservation>& observations, const std::optional<Pose3>& X_WC,
        unsigned stream, double extent_noise)
      : time(time),
        observations(observations),
        X_WC(X_WC),
        bit(1u << stream),
        extent_variance(extent_noise * extent_noise),
        positions(positions_of(observations)),
        point_set{positions},
        tree(3, point_set, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
  static std::vector<Eigen::Vector3d> positions_of(const std::vector<ActionObservation>& observations) {
    std::vector<Eigen::Vector3d> out(observations.size());
    for (std::size_t i = 0; i < observations.size(); ++i) out[i] = observations[i].X_WA.translation();
    return out;
  }

  const double time;
  const std::vector<ActionObservation>& observations;
  const std::optional<Pose3>& X_WC;
  const std::uint32_t bit;
  const double extent_variance;
  const std::vector<Eigen::Vector3d> positions;
  const PointSet point_set;
  KdTree tree;
};

FusionStats Fusion::step(double time, const std::vector<ActionObservation>& observations,
                         const std::optional<Pose3>& X_WC, unsigned stream) {
  AFFORD_DEMAND(stream < 32);
  FusionStats stats;
  stats.observations = observations.size();
  for (const auto& o : observations) {
    require_input(o.X_AE.size() == 1 || o.X_AE.size() == 2,
                  fmt::format("hypothesis_fusion: an observation has {} end effectors; one or two expected",
                              o.X_AE.size()));
  }
  const Frame f(time, observations, X_WC, stream, params_.extent_noise);
  const std::size_t n_h = hypotheses_.size();
  candidates_.clear();
  hypothesis_match_.assign(n_h, -1);
  match_p_.assign(n_h, 0.0);
  observation_match_.assign(observations.size(), -1);
  gated_.assign(observations.size(), 0);
  if (!observations.empty()) gate_and_score(f);
  assign();
  for (std::size_t h = 0; h < n_h; ++h) {
    if (hypothesis_match_[h] >= 0) {
      fuse(h, f);
      ++stats.matched;
    } else if (missed(hypotheses_[h], f)) {
      ++stats.missed;
    }
  }
  stats.removed = remove_vanished();
  create(f, stats);
  stats.hypotheses = hypotheses_.size();
  return stats;
}

void Fusion::gate_and_score(const Frame& f) {
  std::vector<std::pair<std::uint32_t, double>> in_sphere;
  const nanoflann::SearchParams unsorted(32, 0.0f, false);
  for (std::size_t h = 0; h < hypotheses_.size(); ++h) {
    const Hypothesis& hyp = hypotheses_[h];
    const double dt = std::clamp(f.time - hyp.last_update, 0.0, params_.max_dt);
    const Eigen::Vector3d& t_h = hyp.X_WA().translation();
    Matrix6d s =
        hyp.filter.covariance() + Matrix6d(q_rate_.asDiagonal()) * dt + measurement_noise(t_h, f.X_WC);
    s.bottomRightCorner<3, 3>() += f.extent_variance * hyp.spread;
    const Eigen::Matrix3d s_t = s.bottomRightCorner<3, 3>(), s_r = s.topLeftCorner<3, 3>();
    const double radius = 3.0 * std::sqrt(s_t.cwiseAbs().rowwise().sum().maxCoeff());
    in_sphere.clear();
    f.tree.radiusSearch(t_h.data(), radius * radius, in_sphere, unsorted);
    if (in_sphere.empty()) continue;
    const Eigen::Matrix3d s_t_inv = s_t.inverse(), s_r_inv = s_r.inverse();
    const double log_det_r = std::log(s_r.determinant());
    const double log_norm = 0.5 * (6.0 * kLog2Pi + std::log(s_t.determinant()) + log_det_r);
    // log of the density of an observation of some other action: uniform over the region the
    // frame's observations are taken from (the sphere of visibility_radius, or the gate when
    // larger) and over every rotation (the ball of radius pi).
    const double region = std::max(params_.visibility_radius, radius);
    const double log_other =
        -std::log(kBall * region * region * region) - std::log(kBall * M_PI * M_PI * M_PI);
    const Eigen::Quaterniond r_h_inv = hyp.X_WA().rotation().conjugate();
    for (const auto& [i, d2] : in_sphere) {
      const ActionObservation& o = f.observations[i];
      if (o.X_AE.size() != hyp.X_AE.size() || !same_action(hyp, o)) continue;
      const Eigen::Vector3d e_r = geometry::so3_log(r_h_inv * o.X_WA.rotation());
      const double d_r = e_r.dot(s_r_inv * e_r);
      if (d_r > params_.orientation_gate) continue;
      const Eigen::Vector3d e_t = o.X_WA.translation() - t_h;
      const double d_t = e_t.dot(s_t_inv * e_t);
      if (d_t > params_.position_gate) continue;
      const double score = -0.5 * (d_t + d_r) - log_norm;
      candidates_.push_back({score, 1.0 / (1.0 + std::exp(log_other - score)), std::uint32_t(h), i});
      gated_[i] = 1;
    }
  }
}

void Fusion::assign() {
  std::sort(candidates_.begin(), candidates_.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  for (const Candidate& c : candidates_) {
    if (hypothesis_match_[c.hypothesis] >= 0 || observation_match_[c.observation] >= 0) continue;
    hypothesis_match_[c.hypothesis] = std::int32_t(c.observation);
    observation_match_[c.observation] = std::int32_t(c.hypothesis);
    match_p_[c.hypothesis] = c.p;
  }
}

// Fuse the pose and step the observed affordances with o1.
void Fusion::fuse(std::size_t h, const Frame& f) {
  Hypothesis& hyp = hypotheses_[h];
  const ActionObservation& o = f.observations[std::size_t(hypothesis_match_[h])];
  const ExistenceParams& hmm = params_.existence;
  const double dt = std::clamp(f.time - hyp.last_update, 0.0, params_.max_dt);
  hyp.filter.propagate_static(Matrix6d(q_rate_.asDiagonal()) * dt);
  Matrix6d r = measurement_noise(o.X_WA.translation(), f.X_WC);
  r.bottomRightCorner<3, 3>() += f.extent_variance * o.spread;
  hyp.filter.update_pose(o.X_WA, r);
  hyp.last_update = std::max(hyp.last_update, f.time);
  hyp.last_seen = std::max(hyp.last_seen, f.time);
  hyp.X_AE = o.X_AE;
  hyp.primitive_ids = o.primitive_ids;
  hyp.samples = o.samples;
  hyp.spread = o.spread;
  hyp.extent = o.extent;
  if (o.spread.trace() > 0.0) {
    // A region: its samples stay where this frame saw them. Its centroid moves with what is
    // seen of it, so the filtered mean follows the action, not the samples' geometry; a single
    // pose keeps the fused one.
    const Pose3 X_HO = hyp.X_WA().inverse() * o.X_WA;
    for (auto& X : hyp.X_AE) X = X_HO * X;
    for (auto& sample : hyp.samples)
      for (auto& X : sample.X_AE) X = X_HO * X;
  }
  const std::size_t old_beliefs = hyp.beliefs.size();
  std::vector<char> seen(old_beliefs, 0);
  for (const auto& a : o.affordances) {
    auto it = std::find_if(hyp.beliefs.begin(), hyp.beliefs.end(),
                           [&](const AffordanceBelief& b) { return b.label == a.label; });
    if (it == hyp.beliefs.end()) {
      AffordanceBelief b;
      b.label = a.label, b.source = a.source, b.certainty = a.certainty;
      b.observation_count = 1, b.streams = f.bit;
      hyp.beliefs.push_back(std::move(b));
      continue;
    }
    const std::size_t k = std::size_t(it - hyp.beliefs.begin());
    if (k < old_beliefs) seen[k] = 1;
    it->existence.step(true, match_p_[h], hmm);
    it->certainty = a.certainty, it->source = a.source;
    ++it->observation_count;
    it->streams |= f.bit;
  }
  for (std::size_t k = 0; k < old_beliefs; ++k) {
    if (!seen[k] && (hyp.beliefs[k].streams & f.bit))
      hyp.beliefs[k].existence.step(false, hmm.detection_probability, hmm);
  }
}

// Should it have been seen? Only by the stream that saw it, in the camera's view, near what this
// frame observed.
bool Fusion::missed(Hypothesis& hyp, const Frame& f) {
  const bool from_this_stream =
      std::any_of(hyp.beliefs.begin(), hyp.beliefs.end(),
                  [&](const AffordanceBelief& b) { return (b.streams & f.bit) != 0; });
  if (!from_this_stream || f.observations.empty()) return false;
  const Eigen::Vector3d& t_h = hyp.X_WA().translation();
  if (params_.use_camera_frustum && f.X_WC && !params_.camera.sees(*f.X_WC, t_h)) return false;
  std::uint32_t nearest = 0;
  double nearest_d2 = 0.0;
  f.tree.knnSearch(t_h.data(), 1, &nearest, &nearest_d2);
  if (nearest_d2 > params_.visibility_radius * params_.visibility_radius) return false;
  // A region (an action of several samples, a patch) seen once and missed where it should be
  // seen again was a fragment of a surface perception split differently since (a region it
  // sees steadily is matched the next frame).
  const bool fragment = hyp.spread.trace() > 0.0 &&
                        std::all_of(hyp.beliefs.begin(), hyp.beliefs.end(), [&](const AffordanceBelief& b) {
                          return b.observation_count < params_.confirm_region_observations;
                        });
  const ExistenceParams& hmm = params_.existence;
  for (auto& b : hyp.beliefs) {
    if (fragment) {
      b.existence = Existence::with_probability(0.0);
    } else if (b.streams & f.bit) {
      b.existence.step(false, hmm.detection_probability, hmm);
    }
  }
  return true;
}

std::size_t Fusion::remove_vanished() {
  for (auto& hyp : hypotheses_) {
    hyp.beliefs.erase(std::remove_if(hyp.beliefs.begin(), hyp.beliefs.end(),
                                     [&](const AffordanceBelief& b) {
                                       return b.existence.probability() < params_.removal_threshold;
                                     }),
                      hyp.beliefs.end());
  }
  const std::size_t before = hypotheses_.size();
  hypotheses_.erase(std::remove_if(hypotheses_.begin(), hypotheses_.end(),
                                   [](const Hypothesis& h) { return h.beliefs.empty(); }),
                    hypotheses_.end());
  return before - hypotheses_.size();
}

// Unmatched observations start hypotheses, unless they were gated by one (a duplicate of what it
// matched) or afford nothing.
void Fusion::create(const Frame& f, FusionStats& stats) {
  for (std::size_t i = 0; i < f.observations.size(); ++i) {
    if (observation_match_[i] >= 0) continue;
    if (gated_[i]) {
      ++stats.duplicates;
      continue;
    }
    const ActionObservation& o = f.observations[i];
    if (o.affordances.empty()) continue;
    Matrix6d p0 = p0_;
    p0.bottomRightCorner<3, 3>() += f.extent_variance * o.spread;
    Hypothesis hyp{next_id_++, PoseUkf(o.X_WA, p0, params_.ukf_alpha),
                   o.X_AE,     o.primitive_ids,
                   {},         f.time,
                   f.time,     f.time,
                   o.samples,  o.spread,
                   o.extent};
    for (const auto& a : o.affordances) {
      if (hyp.belief(a.label)) continue;
      AffordanceBelief b;
      b.label = a.label, b.source = a.source, b.certainty = a.certainty;
      b.observation_count = 1, b.streams = f.bit;
      hyp.beliefs.push_back(std::move(b));
    }
    hypotheses_.push_back(std::move(hyp));
    ++stats.created;
  }
}

// ---- Building observations ----

Pose3 action_frame(const std::vector<Pose3>& X_WE) {
  require_input(X_WE.size() == 1 || X_WE.size() == 2, "hypothesis_fusion: an affordance has " +
                                                          std::to_string(X_WE.size()) +
                                                          " end-effector poses; one or two expected");
  if (X_WE.size() == 1) return X_WE[0];
  return Pose3(X_WE[0].rotation(), 0.5 * (X_WE[0].translation() + X_WE[1].translation()));
}

namespace {

// One sample in the world: its end effectors and its action frame.
struct WorldSample {
  Pose3 X_WA;
  std::array<Pose3, 2> X_WE;
  double certainty;
};

// The rotation of a region's frame: z the mean of its samples' grasp axes, x the world's x (or y,
// when z is near x) made perpendicular to it. A region's samples turn about their grasp axes
// (the hierarchy's pi/2 steps are one action), so their rotations have no mean; their axes do,
// and it moves little from frame to frame.
Eigen::Quaterniond region_rotation(const std::vector<WorldSample>& members) {
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  for (const auto& m : members) z += m.X_WA.rotation() * Eigen::Vector3d::UnitZ();
  if (z.norm() < 1e-9) return members[0].X_WA.rotation();
  z.normalize();
  const Eigen::Vector3d ref = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix3d R;
  R.col(0) = (ref - ref.dot(z) * z).normalized();
  R.col(2) = z;
  R.col(1) = z.cross(R.col(0));
  return Eigen::Quaterniond(R);
}

// An action from its samples: centroid, rotation, spread, extent; the samples in order. A grouped
// action (numbered by the hierarchy) is framed by region_rotation, a single sample by its own.
ActionObservation make_action(const AffordanceSample& first, const std::vector<WorldSample>& members,
                              bool grouped) {
  const std::size_t hands = first.X_FE.size();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  std::size_t best = 0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    centroid += members[m].X_WA.translation();
    if (members[m].certainty > members[best].certainty) best = m;
  }
  centroid /= double(members.size());
  ActionObservation o;
  o.X_WA = Pose3(grouped ? region_rotation(members) : members[0].X_WA.rotation(), centroid);
  const Pose3 X_AW = o.X_WA.inverse();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& m : members) {
    const Eigen::Vector3d d = m.X_WA.translation() - centroid;
    o.spread += d * d.transpose();
    const Eigen::Vector3d p_A = X_AW * m.X_WA.translation();
    lo = lo.cwiseMin(p_A), hi = hi.cwiseMax(p_A);
  }
  o.spread /= double(members.size());
  o.extent = 0.5 * (hi - lo);
  for (const auto& m : members) {
    ActionSample a;
    a.certainty = m.certainty;
    for (std::size_t e = 0; e < hands; ++e) a.X_AE.push_back(X_AW * m.X_WE[e]);
    o.samples.push_back(std::move(a));
  }
  o.X_AE = o.samples[best].X_AE;
  o.affordances.push_back({first.label, members[best].certainty, first.source});
  o.primitive_ids = first.primitive_ids;
  return o;
}

}  // namespace

void observations_from_samples(const std::vector<AffordanceSample>& samples, const Pose3& X_WF,
                               std::vector<ActionObservation>& out) {
  std::unordered_map<std::uint32_t, std::size_t> action_of;  // action number -> index in `members`
  std::vector<std::size_t> first;                            // each action's first sample
  std::vector<std::vector<WorldSample>> members;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const AffordanceSample& s = samples[i];
    require_input(s.X_FE.size() == 1 || s.X_FE.size() == 2, "hypothesis_fusion: affordance '" + s.label +
                                                                "' has " + std::to_string(s.X_FE.size()) +
                                                                " end-effector poses; one or two expected");
    WorldSample w{Pose3(), {}, s.certainty};
    for (std::size_t e = 0; e < s.X_FE.size(); ++e) w.X_WE[e] = X_WF * s.X_FE[e];
    w.X_WA = s.X_FE.size() == 1 ? w.X_WE[0] : action_frame({w.X_WE[0], w.X_WE[1]});
    std::size_t k = members.size();
    if (s.action != 0) {
      const auto [it, inserted] = action_of.try_emplace(s.action, members.size());
      k = it->second;
      if (!inserted) {
        const AffordanceSample& f = samples[first[k]];
        require_input(f.label == s.label && f.X_FE.size() == s.X_FE.size(),
                      "hypothesis_fusion: action " + std::to_string(s.action) + " has samples of '" +
                          f.label + "' (" + std::to_string(f.X_FE.size()) + " hands) and of '" + s.label +
                          "' (" + std::to_string(s.X_FE.size()) + " hands); an action is one label");
      }
    }
    if (k == members.size()) first.push_back(i), members.emplace_back();
    members[k].push_back(w);
  }
  for (std::size_t k = 0; k < members.size(); ++k)
    out.push_back(make_action(samples[first[k]], members[k], samples[first[k]].action != 0));
}

void Fusion::restore(std::vector<Hypothesis> hypotheses, std::uint64_t next_id) {
  for (const auto& h : hypotheses) {
    require_input(h.id < next_id, "snapshot: hypothesis id " + std::to_string(h.id) +
                                      " is not below next_id " + std::to_string(next_id));
  }
  hypotheses_ = std::move(hypotheses);
  next_id_ = next_id;
}

}  // namespace afford::hypothesis_fusion
