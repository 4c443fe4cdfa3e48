// Sampling S_red (hierarchy paper eq. 19) and evaluating the hierarchy on the samples.
//
// S_red holds the end-effector poses in contact with a primitive, e in dp. We sample dp with
// the spatial step dx and the orientation step dphi (paper: 3 cm and pi/2):
//   plane:    a dx grid over the boundary polygon, and points every dx along the polygon 1 cm
//             inside it (where prismatic grasps close over an edge); z into the plane (-n), x the
//             plane's x axis (interior) or the edge's tangent (boundary), turned by k dphi about z;
//   cylinder: rings every dx along the axis, every dx around; z towards the axis, x along the
//             axis turned by k dphi;
//   sphere:   rings every dx from pole to pole; z towards the centre;
//   torus:    cross-sections every dx along the ring, every dx around the half of the tube that
//             faces along the axis (the side perception saw: outer edge, front, inner edge); z
//             towards the tube's centre line, x along the ring's tangent turned by k dphi.
// Bimanual affordances are evaluated on pairs of poses on the same primitive. The paper says only
// that the reduction of eq. 19 "works in a similar way" for SE(3) x SE(3); all of S_red x S_red
// at 3 cm is millions of pairs on a table (the hands' distance window alone admits ~1800
// partners per pose), nearly all of them the same hint. So pairs are drawn from S_red sampled at
// the coarser pair_step (default 9 cm: the window [beta_L, beta_Sh] of ARMAR-III is 23 cm wide,
// so each pose still meets partners at two or three distances in every direction, and the
// bimanual terms vary with the distance only at the window's ends), which keeps the pairs per
// pose bounded and the pairs per primitive linear in its area. They are found with a uniform
// grid of beta_Sh cells, not by scanning all pairs, and pruned before evaluation by two bounds
// that hold for every bimanual affordance built on Bi-G-Pl or Bi-G-Pr (all of Table II): the
// hands' distance lies in [beta_L, beta_Sh] (widened to where the sigmoids at 1/mm reach the
// threshold: by 1 mm at 0.5, by 1 cm at 1e-4), and G(e1) G(e2) reaches the threshold (a product never exceeds
// its inputs). User bimanual affordances not built on those are evaluated on every pair of the pair samples.
// Certainties are evaluated pruned at the threshold (compiled.hpp): every reported one is exact.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/affordance_hierarchy/compiled.hpp"

namespace afford::affordance_hierarchy {

struct ExtractionParams {
  double step = 0.03;              // Delta x [m]
  double angle_step = M_PI / 2.0;  // Delta phi [rad]
  double edge_inset = 0.01;        // boundary samples this far inside the polygon [m]
  double threshold = 0.5;          // certainties below are not reported
  double pair_step = 0.09;         // Delta x of the poses bimanual pairs are made of [m]
  std::size_t max_pairs = 200000;  // evaluated pairs per primitive at most (evenly strided)
  // Where the robot can act. With action_radius > 0, S_red is sampled at `step` only within
  // action_radius of the base's position (horizontally; Extractor::extract's action_centre), and
  // bimanual pairs only there; beyond it at far_step (0: not at all). A robot acts within its
  // reach of where it stands plus a few steps: the rest of what the camera sees (up to 12 m of
  // floor on the synthetic scenes) costs a coarse pass or nothing.
  double action_radius = 0.0;  // [m]; 0: everywhere at step
  double far_step = 0.0;       // [m]; 0: nothing beyond action_radius

  template <class Visitor>
  void visit(Visitor& v) {
    v("step", step, "spatial sampling step Delta x [m] (paper: 0.03)");
    v("angle_step", angle_step, "orientation step Delta phi [rad] (paper: pi/2)");
    v("edge_inset", edge_inset, "boundary samples lie this far inside the polygon [m]");
    v("threshold", threshold, "report certainties at or above this");
    v("pair_step", pair_step, "spatial step of the poses paired for bimanual affordances [m]");
    v("max_pairs", max_pairs, "bimanual pairs evaluated per primitive at most");
    v("action_radius", action_radius,
      "full-resolution sampling only this far from the base (its reach plus a walking radius) [m]; 0: "
      "everywhere");
    v("far_step", far_step, "sampling step beyond action_radius [m]; 0: no sampling there");
  }
};

struct PoseSample {
  std::uint32_t primitive = 0;  // index into the primitives
  geometry::Pose3 pose;
  double step = 0.0;  // the spatial step it was sampled at [m]; 0: not from a grid
};

// A vertical cylinder around `centre` (world x, y), joined by `box` when given (a pending task's
// region, sampled at full resolution wherever it lies): the poses within either, or with inside
// false those beyond both.
struct SampleRegion {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  bool inside = true;
  const Eigen::AlignedBox3d* box = nullptr;
  bool accepts(const Eigen::Vector3d& t) const {
    const bool within =
        (t.head<2>() - centre).squaredNorm() <= radius * radius || (box != nullptr && box->contains(t));
    return within == inside;
  }
};

// S_red of one primitive (appends to `out`); with `region`, only the poses it accepts.
void sample_poses(const domain::Primitive& p, std::uint32_t index, const ExtractionParams& params,
                  std::vector<PoseSample>& out, const SampleRegion* region = nullptr);

struct ExtractionStats {
  std::size_t samples = 0;          // unimanual poses evaluated
  std::size_t pair_samples = 0;     // poses bimanual pairs were made of
  std::size_t pairs_in_window = 0;  // pairs that passed the bounds (or every pair, unbounded)
  std::size_t pairs_evaluated = 0, pairs_skipped_by_cap = 0;
};

// What one extraction found, compactly: a frame yields 10^4-10^5 certainties above 0.5 (most of
// a table's poses support, many of its pairs are bimanual grasps), so each refers to its poses by
// index instead of holding them.
struct Extraction {
  static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  struct Affordance {
    std::uint32_t label = 0;      // index into `labels`
    std::uint32_t primitive = 0;  // index into the primitives
    std::uint32_t e1 = 0;         // index into `poses`
    std::uint32_t e2 = kNone;     // the second hand's pose (bimanual), or kNone
    double certainty = 0.0;
    bool bimanual() const { return e2 != kNone; }
  };
  std::vector<std::string> labels;  // the hierarchy's labels, by definition index
  std::vector<PoseSample> poses;    // S_red's samples (at step), then the pair samples (at pair_step)
  std::vector<Affordance> affordances;
  ExtractionStats stats;

  const std::string& label(const Affordance& a) const { return labels[a.label]; }
  const geometry::Pose3& e1(const Affordance& a) const { return poses[a.e1].pose; }
  const geometry::Pose3& e2(const Affordance& a) const { return poses[a.e2].pose; }
};

class Extractor {
 public:
  Extractor(const Hierarchy& hierarchy, const Embodiment& embodiment, const ExtractionParams& params = {});
  // Every certainty >= threshold of the given labels (empty: all) on every primitive, at full
  // resolution within params.action_radius of `action_centre` (the base's world x, y) when that
  // is set, and within `focus` (world) wherever it lies. Throws InvalidInput for an unknown label.
  void extract(const std::vector<domain::Primitive>& primitives, Extraction& out,
               const std::vector<std::string>& labels = {},
               const Eigen::Vector2d& action_centre = Eigen::Vector2d::Zero(),
               const Eigen::AlignedBox3d* focus = nullptr) const;

 private:
  struct Pass;  // one extract() call
  // Whether a bimanual label is bounded by Table II's Bi-G-Pl or Bi-G-Pr (so the pair bounds apply).
  bool bounded_by_bimanual_grasp(const std::string& label) const;
  const Hierarchy& hierarchy_;
  Embodiment embodiment_;
  ExtractionParams params_;
  CompiledHierarchy compiled_;
};

}  // namespace afford::affordance_hierarchy
