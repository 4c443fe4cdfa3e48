#include "afford/hypothesis_fusion/patch_heuristics.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "afford/common/decision.hpp"
#include "afford/common/error.hpp"

namespace afford::hypothesis_fusion {
namespace {

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.norm() < 1e-12 || b.norm() < 1e-12) return M_PI / 2.0;
  return std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), -1.0, 1.0));
}

}  // namespace

void PatchHeuristicParams::validate() const {
  for (const auto& [name, value] : {std::pair<const char*, double>{"kappa_flat", kappa_flat},
                                    {"place_area", place_area},
                                    {"orientation_epsilon", orientation_epsilon},
                                    {"hand_span", hand_span}}) {
    require_input(std::isfinite(value) && value > 0.0, std::string("patch_heuristics.") + name + ": " +
                                                           std::to_string(value) +
                                                           " must be a positive number");
  }
  require_input(threshold > 0.0 && threshold <= 1.0,
                "patch_heuristics.threshold: " + std::to_string(threshold) + " must be in (0, 1]");
}

PatchAffordances patch_affordances(const domain::SurfacePatch& patch, const Eigen::Vector3d& up,
                                   const PatchHeuristicParams& params) {
  using decision::delta_r;
  using decision::not_gamma_r;
  if (!patch.normal.allFinite() || patch.normal.norm() < 1e-9 || !std::isfinite(patch.kappa_min) ||
      !std::isfinite(patch.kappa_max)) {
    return {};
  }
  const double tilt = angle_between(patch.normal, up);  // 0: facing up
  const bool convex = patch.kappa_min < -params.kappa_flat;
  const bool flat =
      std::abs(patch.kappa_min) <= params.kappa_flat && std::abs(patch.kappa_max) <= params.kappa_flat;
  PatchAffordances a;
  // Graspability: convex, upper hemisphere (normal within pi/2 of up: not_gamma_r at pi/2), small
  // enough for the hand.
  a.grasp = convex && patch.radius <= 0.5 * params.hand_span ? not_gamma_r(M_PI / 2.0, tilt) : 0.0;
  a.push = delta_r(M_PI / 2.0, params.orientation_epsilon, tilt);
  a.place = flat && patch.area >= params.place_area ? delta_r(0.0, params.orientation_epsilon, tilt) : 0.0;
  return a;
}

geometry::Pose3 patch_hand_pose(const domain::SurfacePatch& patch) {
  const Eigen::Matrix3d L = patch.local_curvature_frame.rotation_matrix();
  Eigen::Matrix3d R;
  R.col(2) = -L.col(2);
  R.col(1) = L.col(1);
  R.col(0) = R.col(1).cross(R.col(2));
  return geometry::Pose3(R, patch.local_curvature_frame.translation());
}

void observations_from_patches(const std::vector<domain::SurfacePatch>& patches, const Eigen::Vector3d& up_F,
                               const PatchHeuristicParams& params, std::uint8_t source, const Pose3& X_WF,
                               std::vector<ActionObservation>& out) {
  for (const auto& patch : patches) {
    ActionObservation o;
    o.X_WA = X_WF * patch.local_curvature_frame;
    o.X_AE.push_back(Pose3());
    // A patch is a region: a disc of its radius about its normal, whose centre moves with how
    // the surface is segmented (covariance r^2 / 4 along each in-plane axis).
    const Eigen::Vector3d n = (X_WF.rotation() * patch.normal).normalized();
    o.spread = 0.25 * patch.radius * patch.radius * (Eigen::Matrix3d::Identity() - n * n.transpose());
    o.extent = Eigen::Vector3d(patch.radius, patch.radius, 0.0);
    if (patch.primitive_id != domain::SurfacePatch::kNoPrimitive)
      o.primitive_ids.push_back(patch.primitive_id);
    const PatchAffordances a = patch_affordances(patch, up_F, params);
    if (std::max({a.grasp, a.push, a.place}) >= params.threshold) {
      o.X_AE[0] = patch.local_curvature_frame.inverse() * patch_hand_pose(patch);
      for (const auto& [label, c] :
           {std::pair<const char*, double>{"G", a.grasp}, {"Ps", a.push}, {"Sp", a.place}}) {
        if (c >= params.threshold) o.affordances.push_back({label, c, source});
      }
    }
    out.push_back(std::move(o));
  }
}

}  // namespace afford::hypothesis_fusion
