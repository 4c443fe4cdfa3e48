// The fusion paper's own observations (III-B): surface patches at their Local Curvature Frame,
// with the affordances of its Table I:
//   Graspability  convex (kappa_min < -kappa_flat), normal in the upper hemisphere, its radius
//                 below half the hand span (it fits in the hand)  -> G
//   Pushability   normal horizontal (Delta^r at pi/2)             -> Ps
//   Placability   flat (|kappa| <= kappa_flat), normal upwards (Delta^r at 0), area at least
//                 place_area                                      -> Sp
// The hand's pose is the Local Curvature Frame with z turned into the surface: y along the
// minimal curvature direction (the fingers along it, the paper's grasp), z = -n, x = y cross z.
// The orientation terms are the hierarchy paper's decision functions (afford/common/decision.hpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/domain/surface_patch.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"

namespace afford::hypothesis_fusion {

struct PatchHeuristicParams {
  double kappa_flat = 5.0;                  // [1/m]: |kappa| below is flat (a radius over 20 cm)
  double place_area = 0.002;                // [m^2]: a supervoxel of at least ~4.5 cm x 4.5 cm
  double orientation_epsilon = M_PI / 8.0;  // [rad]
  double hand_span = 0.130;                 // beta_S [m] (ARMAR-III's, hierarchy paper Table I)
  double threshold = 0.5;                   // affordances at or above this certainty are observed

  template <class Visitor>
  void visit(Visitor& v) {
    v("kappa_flat", kappa_flat, "curvatures below this are flat; convex below -kappa_flat [1/m]");
    v("place_area", place_area, "Placability needs a patch at least this large [m^2]");
    v("orientation_epsilon", orientation_epsilon, "half-width of the normal conditions [rad]");
    v("hand_span", hand_span,
      "the hand's span beta_S: Graspability needs a patch radius below half of it [m]");
    v("threshold", threshold, "patch affordances at or above this certainty are observed");
  }
  // Throws InvalidInput naming the parameter that is not a positive number (threshold: in (0, 1]).
  void validate() const;
};

// Table I's certainties on one patch, with `up` in the patch's frame.
struct PatchAffordances {
  double grasp = 0.0, push = 0.0, place = 0.0;
};
PatchAffordances patch_affordances(const domain::SurfacePatch& patch, const Eigen::Vector3d& up,
                                   const PatchHeuristicParams& params);

// The hand on a patch: its Local Curvature Frame with z into the surface.
geometry::Pose3 patch_hand_pose(const domain::SurfacePatch& patch);

// One action observation per patch of a frame F (X_WF), at X_WF * LCF, a disc of the patch's
// radius; its affordances those at or above the threshold (labels G, Ps, Sp, with `source`), the
// end effector at patch_hand_pose relative to the LCF. A patch that affords nothing is still an
// observation: where a patch was and nothing is afforded, the fusion's existence HMM is told.
// `up_F`: the world's up in frame F.
void observations_from_patches(const std::vector<domain::SurfacePatch>& patches, const Eigen::Vector3d& up_F,
                               const PatchHeuristicParams& params, std::uint8_t source, const Pose3& X_WF,
                               std::vector<ActionObservation>& out);

}  // namespace afford::hypothesis_fusion
