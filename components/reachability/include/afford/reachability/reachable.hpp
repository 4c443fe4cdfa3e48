// Reachable hypotheses (whole-body paper III-C and III-D, eqs. 12-14).
//
// A hypothesis is an action at end-effector poses in the world (fused by hypothesis fusion, or
// straight from the hierarchy). For a base pose X_WB, each end effector whose map applies scores
// it by eq. 12: the best S_e(x, R) over Omega_(p,h), the orientations the affordance allows.
// Table I fixes one axis of the end effector: contact affordances (support, lean, push) fix z
// (into the surface) and leave the rotation about it free; grasps, holds, lifts and turns fix the
// grasp and leave the rotation about the primitive's axis (x, see the hierarchy's rules) free.
// Omega is that circle sampled at `orientation_samples` angles.
//
// Eq. 13 keeps the hypotheses with stability > sigma. Eq. 14's hotspot is the point of a
// primitive where an affordance is most stable: the hypotheses of one primitive and label are
// the samples of that primitive's surface, so the hotspot is the best of them.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/domain/hypothesis.hpp"
#include "afford/reachability/stability_map.hpp"

namespace afford::reachability {

struct EndEffectorMap {
  std::string name;  // e.g. left_hand
  std::shared_ptr<const StabilityMap> map;
  std::vector<std::string> labels;  // affordance labels it scores; "*" = every unimanual label
};

struct ReachabilityParams {
  // sigma of eq. 13; the paper leaves it open. 0.1: the centre of mass at least a tenth of the
  // way from the polygon's edge to its centre.
  double stability_threshold = 0.1;
  // Samples of the free rotation in Omega_(p,h); 16 steps of 22.5 deg, finer than the maps' 0.75
  // rad bins, so the circle visits every bin it crosses.
  int orientation_samples = 16;
  // Labels whose free axis is z (contacts); every other label turns about x.
  std::vector<std::string> z_free_labels{"Sp", "Ln", "Ps", "Bi-Sp", "Bi-Ln", "Bi-Ps"};
  // Labels scored with their own orientation only.
  std::vector<std::string> fixed_labels{};
  // The two hands of bimanual ("Bi-" labels) hypotheses.
  std::string left_hand = "left_hand";
  std::string right_hand = "right_hand";
  template <class V>
  void visit(V& v) {
    v("stability_threshold", stability_threshold, "sigma of eq. 13: keep hypotheses more stable than this");
    v("orientation_samples", orientation_samples, "samples of the free rotation of Omega (eq. 12)");
    v("z_free_labels", z_free_labels, "labels free to turn about the end effector's z (contacts)");
    v("fixed_labels", fixed_labels, "labels scored at their own orientation only");
    v("left_hand", left_hand, "end effector taking one pose of a bimanual hypothesis");
    v("right_hand", right_hand, "end effector taking the other");
  }
};

// One hypothesis as reachability sees it: an action, at the end-effector poses of its samples
// (a region of its label on its primitive), or at end_effector_poses alone when it has none.
struct Candidate {
  std::uint64_t id = 0;
  std::vector<geometry::Pose3> end_effector_poses;      // X_WE, one or two
  std::uint32_t primitive = 0;                          // groups eq. 14's hotspots
  std::string label;                                    // the affordance scored (the most certain)
  std::vector<std::vector<geometry::Pose3>> samples{};  // X_WE of each sample, one or two each
};

// The candidate of a hypothesis: its end-effector poses and samples, first primitive and most
// existent affordance (existence x certainty; ties by order). Throws InvalidInput when it has no
// affordance.
Candidate candidate_of(const domain::HypothesisView& h);

struct EndEffectorScore {
  std::string end_effector;
  double stability = 0.0;       // eq. 12
  double manipulability = 0.0;  // in the cell that gave the stability
  bool reachable = false;       // stability > sigma
  geometry::Pose3 best_pose_B;  // the pose in Omega that gave it, in B
};

struct ScoredCandidate {
  std::vector<EndEffectorScore> scores;  // of the best sample
  double stability = 0.0;  // the hypothesis' value: best end effector (both hands: the weaker), best sample
  std::size_t best_sample = 0;                               // the sample that gave it (0 without samples)
  std::vector<std::vector<EndEffectorScore>> sample_scores;  // per sample (empty without samples)
  std::vector<double> sample_stability;
  bool reachable = false;  // in H_R (eq. 13)
  bool hotspot = false;    // eq. 14: best of its primitive and label
  double hotspot_score = 0.0;
};

class ReachabilityScorer {
 public:
  // Throws InvalidInput for maps missing, duplicated names or bad parameters.
  ReachabilityScorer(std::vector<EndEffectorMap> maps, ReachabilityParams params);

  const std::vector<EndEffectorMap>& maps() const { return maps_; }
  const ReachabilityParams& params() const { return params_; }

  // Eq. 12 at one pose of one end effector, X_BE in the base frame.
  EndEffectorScore score_pose(const EndEffectorMap& map, const geometry::Pose3& X_BE,
                              const std::string& label) const;
  // Eqs. 12-14 for every candidate at base pose X_WB, each scored at its most stable sample.
  // Unreachable ones are returned too (reachable = false), in the input order.
  std::vector<ScoredCandidate> score(const std::vector<Candidate>& candidates,
                                     const geometry::Pose3& X_WB) const;

  static bool is_bimanual(const std::string& label) { return label.rfind("Bi-", 0) == 0; }

 private:
  const EndEffectorMap* find(const std::string& name) const;
  // Eq. 12 at one pose set of a candidate: the scores and the hypothesis's value.
  double score_poses(const std::vector<geometry::Pose3>& X_WE, const std::string& label,
                     const geometry::Pose3& X_BW, std::vector<EndEffectorScore>& scores) const;
  bool applies(const EndEffectorMap& map, const std::string& label) const;
  std::vector<EndEffectorMap> maps_;
  ReachabilityParams params_;
  std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>> rotations_x_, rotations_z_;
  std::vector<double> angles_, cos_, sin_;
};

}  // namespace afford::reachability
