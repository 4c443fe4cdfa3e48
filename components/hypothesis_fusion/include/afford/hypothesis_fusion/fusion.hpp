// Spatio-temporal fusion of action observations into tracked hypotheses (fusion paper III-C):
// correspondence search, a UKF on manifolds per pose (ukf.hpp) and a 2-state HMM per affordance
// (existence.hpp). No DDS: the node (fusion_node.hpp) converts messages to ActionObservations.
//
// One step takes the observations A_t = (X, t, {a_i}) of one frame of one input stream, already
// in the world frame, and
//  1. gates: for every hypothesis, the observations inside the sphere r = 3 sigma_m around it
//     (kd-tree, nanoflann), where sigma_m^2 bounds the largest eigenvalue of the position block
//     of S = P + Q dt + R, the covariance an observation of it has. The paper writes the
//     hypothesis's own Sigma_t and max diag; once a hypothesis is fused to millimetres its own
//     Sigma_t would reject its own noisy observations, so the measurement noise is added as the
//     predictive distribution says, and Gershgorin's bound replaces max diag, which encloses the
//     3-sigma ellipsoid only when it is axis-aligned (a depth-dominated R seen from an oblique
//     camera is not). Inside the sphere a pair must pass chi^2(3) gates (99.7 %) on the position
//     and on the orientation residual: the sphere is the search, the 3-sigma ellipsoid the gate
//     (a sphere as wide as the depth noise would otherwise hand a hypothesis a neighbour's
//     observation ten lateral sigmas away, whose p(C | R, t) ~ 0 wipes out its existence).
//  2. scores every gated pair with log p(R | C) p(t | C) (the concentrated Gaussians, tangent-space
//     residual Log(R_h^T R_o)) and assigns greedily, best first, each hypothesis and observation
//     at most once;
//  3. fuses each assigned pair (UKF-M update) and steps each observed affordance's HMM with o1
//     and p = p(C | R, t), the correspondence certainty (paper III-C.2). The paper's Bayes rule
//     p(C | R, t) = p(C) p(R | C) p(t | C) / (p(R) p(t)) is evaluated with the marginal by total
//     probability: p(C) = 1/2, and an observation of some other action is uniform over the
//     region observations are compared in (the visibility sphere) and over all rotations, so
//     p = N / (N + u), N = p(R | C) p(t | C), u = 1 / (V_sphere V_rotations). Inside the gate
//     this is close to 1 unless the hypothesis is still very uncertain. The affordance's own
//     certainty is kept beside it (the last observed value), not multiplied in;
//  4. steps with o2 every affordance of this stream that should have been seen and was not: its
//     hypothesis was not matched (or the observation lacked the affordance), lies in the
//     camera's frustum (when the camera pose is known) and the frame observed something within
//     visibility_radius of it — the region was seen, the action was not there;
//  5. drops affordances whose existence fell under removal_threshold and hypotheses left with
//     none, and starts a hypothesis (P0 = diag(sigma_R0^2, sigma_t0^2)) from every observation no
//     hypothesis gated. An observation inside a matched hypothesis's gate that lost to a better
//     one is the same action seen twice (dense sampling) and is dropped as a duplicate.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/hypothesis_fusion/existence.hpp"
#include "afford/hypothesis_fusion/ukf.hpp"

namespace afford::hypothesis_fusion {

// A pinhole camera: which world points a frame could have seen.
struct CameraModel {
  std::uint32_t width = 640, height = 480;
  double fx = 580.0, fy = 580.0, cx = 319.5, cy = 239.5;
  double min_depth = 0.5, max_depth = 8.0;
  double border = 10.0;  // [px] a point this close to the image border may or may not be seen

  template <class Visitor>
  void visit(Visitor& v) {
    v("width", width, "image width [px]");
    v("height", height, "image height [px]");
    v("fx", fx, "focal length x [px]");
    v("fy", fy, "focal length y [px]");
    v("cx", cx, "principal point x [px]");
    v("cy", cy, "principal point y [px]");
    v("min_depth", min_depth, "nearest depth the sensor measures [m]");
    v("max_depth", max_depth, "farthest depth the sensor measures [m]");
    v("border", border, "points this close to the image border do not count as seen [px]");
  }
  // True when p_W projects into the image, `border` pixels inside its edges, within the depth
  // range (camera optical frame C).
  bool sees(const Pose3& X_WC, const Eigen::Vector3d& p_W) const;
};

struct FusionParams {
  double initial_sigma_position = 0.01;  // paper IV-A: 1 cm
  double initial_sigma_rotation = 0.1;   // paper IV-A: 0.1 rad
  double measurement_sigma_position = 0.01;
  double measurement_sigma_rotation = 0.1;
  // Depth noise of an RGB-D sensor grows with z^2 (disparity noise; Kinect v1 ~2.85 mm/m^2):
  // with the camera pose known, the position noise is sigma_p laterally and sigma_p + k z^2 along
  // the viewing ray, rotated into the world. 0: isotropic sigma_p.
  double measurement_depth_coefficient = 0.0;
  double process_sigma_position = 0.002;  // random walk [m / sqrt(s)]
  double process_sigma_rotation = 0.02;   // random walk [rad / sqrt(s)]
  double max_dt = 1.0;                    // [s] process noise accrues over at most this long a gap
  double ukf_alpha = 1e-3;
  double position_gate = 14.16;     // chi^2(3) at 99.7 %: the 3-sigma ellipsoid inside the sphere
  double orientation_gate = 14.16;  // chi^2(3) at 99.7 %: its analogue for the rotation
  // The paper leaves it open. Reported gone (< 0.5) after two missed frames, a hypothesis is kept
  // until six, so that three missed detections in a row (1e-3 per frame at a 10 % miss rate)
  // do not give a static action a new id; 0.1 (removal after three or four) did, 14 times in the
  // synthetic evaluation's 10 runs.
  double removal_threshold = 0.01;
  double visibility_radius = 0.2;
  // A region (an action of several samples, or a surface patch) observed fewer times than this and
  // then missed where it should have been seen is removed at once (1: never): it was a fragment of
  // a surface that perception splits differently from frame to frame. Single poses decay by the
  // HMM alone.
  std::uint32_t confirm_region_observations = 2;
  // An action's frame is the centroid of its region's samples, which moves as more or less of the
  // region is seen: its position noise grows by this fraction of the samples' spread (their
  // covariance; 0 for a single pose). 0.25: a half-seen region's centroid is off by about a
  // quarter of its extent.
  double extent_noise = 0.25;
  bool use_camera_frustum = true;
  ExistenceParams existence;
  CameraModel camera;

  template <class Visitor>
  void visit(Visitor& v) {
    v("initial_sigma_position", initial_sigma_position,
      "standard deviation of a new hypothesis's position [m] (paper: 0.01)");
    v("initial_sigma_rotation", initial_sigma_rotation,
      "standard deviation of a new hypothesis's rotation [rad] (paper: 0.1)");
    v("measurement_sigma_position", measurement_sigma_position, "observation noise, position [m]");
    v("measurement_sigma_rotation", measurement_sigma_rotation, "observation noise, rotation [rad]");
    v("measurement_depth_coefficient", measurement_depth_coefficient,
      "observation noise along the viewing ray grows by this times depth^2 [1/m] (needs the camera pose; 0: "
      "isotropic)");
    v("process_sigma_position", process_sigma_position, "process noise, position random walk [m/sqrt(s)]");
    v("process_sigma_rotation", process_sigma_rotation, "process noise, rotation random walk [rad/sqrt(s)]");
    v("max_dt", max_dt, "process noise accrues over at most this long a gap [s]");
    v("ukf_alpha", ukf_alpha, "UKF-M sigma-point spread alpha");
    v("position_gate", position_gate,
      "largest squared Mahalanobis distance of a corresponding position (chi^2, 3 dof)");
    v("orientation_gate", orientation_gate,
      "largest squared Mahalanobis distance of a corresponding rotation (chi^2, 3 dof)");
    v("removal_threshold", removal_threshold, "affordances whose existence falls below this are removed");
    v("visibility_radius", visibility_radius,
      "a hypothesis counts as seen-but-missing when the frame observed something this close [m]");
    v("confirm_region_observations", confirm_region_observations,
      "a region observed fewer times than this is removed at its first miss (1: never)");
    v("extent_noise", extent_noise,
      "an action's position noise grows by this fraction of its samples' spread");
    v("use_camera_frustum", use_camera_frustum,
      "only hypotheses inside the camera's view can be missed (needs the camera pose)");
    v("existence", existence, "");
    v("camera", camera, "");
  }
  // Throws InvalidInput naming the first parameter out of range.
  void validate() const;
};

struct ObservedAffordance {
  std::string label;
  double certainty = 1.0;
  std::uint8_t source = 0;  // afford_msgs Affordance SOURCE_*
};

// One place in an action's region where it can be taken.
struct ActionSample {
  std::vector<Pose3> X_AE;  // end effectors in the action frame: 1, or 2 (bimanual)
  double certainty = 0.0;
};

// A_t = (X, t, {a_i}) of the paper; t is the step's time. An action is a region of samples (see
// group_actions); the paper's single pose is a region of one.
struct ActionObservation {
  Pose3 X_WA;  // the action frame (the LCF for patches)
  std::vector<ObservedAffordance> affordances;
  std::vector<Pose3> X_AE;  // end effectors of the best sample: 1, or 2 (bimanual)
  std::vector<std::uint32_t> primitive_ids;
  std::vector<ActionSample> samples;  // the region's best samples, best first; empty: X_AE only
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();  // covariance of the region's sample positions (W)
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();  // half the region's size along A's axes [m]
};

struct AffordanceBelief {
  std::string label;
  std::uint8_t source = 0;
  double certainty = 0.0;  // the last observed certainty
  Existence existence;
  std::uint32_t observation_count = 0;
  std::uint32_t streams = 0;  // bit s: input stream s has observed it
};

struct Hypothesis {
  std::uint64_t id = 0;
  PoseUkf filter;
  std::vector<Pose3> X_AE;  // from the last observation (a region's: where it was seen, relative to the mean)
  std::vector<std::uint32_t> primitive_ids;
  std::vector<AffordanceBelief> beliefs;
  double first_seen = 0.0, last_seen = 0.0;  // [s]
  double last_update = 0.0;                  // time the covariance was last propagated to [s]
  // The region, from the last observation: its best samples (X_AE relative to the mean), the
  // spread of its sample positions and its extent (ActionObservation).
  std::vector<ActionSample> samples;
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();

  const Pose3& X_WA() const { return filter.mean(); }
  // The largest existence over the affordances.
  double existence() const;
  const AffordanceBelief* belief(const std::string& label) const;
};

struct FusionStats {
  std::size_t observations = 0, matched = 0, created = 0, duplicates = 0;
  std::size_t missed = 0;   // hypotheses that should have been seen and were not
  std::size_t removed = 0;  // hypotheses dropped (existence under the threshold)
  std::size_t hypotheses = 0;
};

class Fusion {
 public:
  // Throws InvalidInput for parameters out of range.
  explicit Fusion(const FusionParams& params);

  // One frame of input stream `stream` (0..31: one per topic) at `time` [s]. X_WC is that frame's
  // camera pose when known.
  FusionStats step(double time, const std::vector<ActionObservation>& observations,
                   const std::optional<Pose3>& X_WC = std::nullopt, unsigned stream = 0);

  const std::vector<Hypothesis>& hypotheses() const { return hypotheses_; }
  const FusionParams& params() const { return params_; }
  // The id the next new hypothesis gets.
  std::uint64_t next_id() const { return next_id_; }
  // Replaces the state with one saved earlier (snapshot.hpp). Throws InvalidInput when `next_id`
  // is not above every hypothesis id (ids must stay unique after a restart).
  void restore(std::vector<Hypothesis> hypotheses, std::uint64_t next_id);

 private:
  FusionParams params_;
  // R for an observation at p_W seen from X_WC (isotropic without a camera pose).
  Matrix6d measurement_noise(const Eigen::Vector3d& p_W, const std::optional<Pose3>& X_WC) const;
  Matrix6d r_, p0_;
  Vector6d q_rate_;
  std::uint64_t next_id_ = 1;
  std::vector<Hypothesis> hypotheses_;
  // Per-step scratch, kept to reuse its memory.
  struct Candidate {
    double score;  // log p(R | C) p(t | C)
    double p;      // p(C | R, t) in [0, 1]
    std::uint32_t hypothesis, observation;
  };
  std::vector<Candidate> candidates_;
  std::vector<std::int32_t> observation_match_, hypothesis_match_;
  std::vector<double> match_p_;
  std::vector<char> gated_;

  // The stages of step(), on one frame's observations (their k-d tree, the camera, the stream).
  struct Frame;
  void gate_and_score(const Frame& f);       // 1-2: candidates_
  void assign();                             // the best-scored pairs, each hypothesis and observation once
  void fuse(std::size_t h, const Frame& f);  // 3: hypothesis h with its observation
  bool missed(Hypothesis& hyp, const Frame& f);     // 4: unmatched where it should have been seen
  std::size_t remove_vanished();                    // 5: beliefs and hypotheses below removal_threshold
  void create(const Frame& f, FusionStats& stats);  // 5: a hypothesis per new observation
};

// ---- Building observations ----

// One evaluated affordance as the extractors publish it (end-effector poses in frame F).
struct AffordanceSample {
  std::string label;
  std::uint8_t source = 0;
  double certainty = 0.0;
  std::vector<std::uint32_t> primitive_ids;
  std::vector<Pose3> X_FE;   // 1, or 2 (left, right)
  std::uint32_t action = 0;  // samples with one non-zero number are one action; 0: its own
};

// The action frame of end-effector poses: the pose itself for one hand; for two hands the
// midpoint with the first hand's rotation.
Pose3 action_frame(const std::vector<Pose3>& X_WE);

// The observations of a frame's samples (in frame F, X_WF into the world): one action per
// non-zero action number, framed at the centroid of its samples' action frames, z their mean
// grasp axis and x the world's x made perpendicular to it (the samples turn about their axes:
// their rotations have no mean), its samples in the order given (the hierarchy sends the best first), its
// affordance certainty the best sample's; every sample without a number is an action of its own, framed by
// its own pose (the paper's observation). Appends to
// `out`. Throws InvalidInput for a sample without one or two end effectors, or an action whose
// samples differ in label or hand count.
void observations_from_samples(const std::vector<AffordanceSample>& samples, const Pose3& X_WF,
                               std::vector<ActionObservation>& out);

}  // namespace afford::hypothesis_fusion
