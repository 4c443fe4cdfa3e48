// The whole-body paper's affordance rules, an alternative extractor with the hierarchy's output
// (Extraction, then the same AffordanceArray with source RULE_SET). The fusion paper's patch
// heuristics are fusion's own (afford/hypothesis_fusion/patch_heuristics.hpp).
//
// The whole-body paper's Table I, on primitives:
//   Support  planar  n up z_world, area a >= lambda1           z_eef into the surface (-n)
//   Lean     planar  n perpendicular to z_world, a >= lambda2  z_eef into the surface
//   Grasp    planar  a in [lambda3, lambda4]                   y_eef along the plane's long axis d
//            curved  r in [lambda5, lambda6], |d| <= lambda7   around the axis d
//   Hold     curved  r in [lambda8, lambda9], |d| >= lambda10  around the axis d
// (d: a cylinder's axis, |d| its length; spheres are curved with |d| = 2r.) The paper's "z_eef up
// n" is for its TCP frames (Fig. 6 there, z out of the palm); in this project's end-effector
// convention (hierarchy paper Fig. 6, z into the grasp) the same hand pose has z = -n. Poses are
// S_red's samples (extraction.hpp) that meet the EEF column: planes keep the turns whose x axis
// lies along d or across it as the column says, curved primitives those with x along the axis
// (so y closes around it, as the hierarchy's G-Pr). Labels are the hierarchy's: Sp, Ln, G, Hd.
// The conditions on size are hard (the table's); the orientation conditions use Delta^r of the
// hierarchy paper (eq. 8, epsilon = pi/8) so a plane tilted by a few degrees keeps most of its
// certainty and one tilted by 30 degrees has none.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "afford/affordance_hierarchy/extraction.hpp"

namespace afford::affordance_hierarchy {

struct WholeBodyRuleParams {
  // Defaults for a hand of ARMAR-III's size on household and industrial surfaces.
  double support_min_area = 0.04;  // lambda1 [m^2]: two hand footprints (0.2 m x 0.2 m)
  double lean_min_area = 0.25;     // lambda2 [m^2]: a wall or door, not a box's side
  double grasp_min_area = 0.0025;  // lambda3 [m^2]: a 5 cm x 5 cm face is still graspable
  double grasp_max_area = 0.04;    // lambda4 [m^2]: a 20 cm x 20 cm face fits between the hands' fingers
  double grasp_min_radius = 0.01;  // lambda5 [m]
  double grasp_max_radius = 0.06;  // lambda6 [m]: a 12 cm can
  double grasp_max_length = 0.30;  // lambda7 [m]: short, graspable as a whole
  double hold_min_radius = 0.01;   // lambda8 [m]
  double hold_max_radius = 0.04;   // lambda9 [m]: a handrail or a ladder's rung
  double hold_min_length = 0.30;   // lambda10 [m]: long enough to slide along
  double orientation_epsilon = M_PI / 8.0;  // half-width of "up" / "perpendicular" [rad]

  template <class Visitor>
  void visit(Visitor& v) {
    v("support_min_area", support_min_area,
      "lambda1: Support needs a horizontal plane at least this large [m^2]");
    v("lean_min_area", lean_min_area, "lambda2: Lean needs a vertical plane at least this large [m^2]");
    v("grasp_min_area", grasp_min_area, "lambda3: planar Grasp from this area [m^2]");
    v("grasp_max_area", grasp_max_area, "lambda4: planar Grasp up to this area [m^2]");
    v("grasp_min_radius", grasp_min_radius, "lambda5: curved Grasp from this radius [m]");
    v("grasp_max_radius", grasp_max_radius, "lambda6: curved Grasp up to this radius [m]");
    v("grasp_max_length", grasp_max_length, "lambda7: curved Grasp up to this length [m]");
    v("hold_min_radius", hold_min_radius, "lambda8: Hold from this radius [m]");
    v("hold_max_radius", hold_max_radius, "lambda9: Hold up to this radius [m]");
    v("hold_min_length", hold_min_length, "lambda10: Hold from this length [m]");
    v("orientation_epsilon", orientation_epsilon, "half-width of the orientation conditions [rad]");
  }
};

// The whole-body paper's Table I on primitives; `sampling` gives S_red's steps and the reporting
// threshold. Labels: Sp, Ln, G, Hd.
void whole_body_rules(const std::vector<domain::Primitive>& primitives, const WholeBodyRuleParams& rules,
                      const ExtractionParams& sampling, Extraction& out);

}  // namespace afford::affordance_hierarchy
