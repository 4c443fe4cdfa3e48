// Body-scaled parameters of an embodiment (hierarchy paper Table I, Fig. 4) and the constants
// lambda_1..lambda_5 of Table II, in metres. Loaded from YAML (embodiments/*.yaml ship the
// paper's human, ARMAR-III and ARMAR-4); any other robot is one more file.
#pragma once

#include <string>

namespace afford::affordance_hierarchy {

struct Embodiment {
  std::string name = "armar3";
  // Table I [m]; the defaults are ARMAR-III's, the embodiment of all the paper's experiments.
  double hand_length = 0.170;      // beta_L
  double hand_breadth = 0.100;     // beta_B
  double hand_span = 0.130;        // beta_S
  double shoulder_length = 0.400;  // beta_Sh
  // A human's shoulder length is 0.258 H (Table I, after [27]): with body_height > 0,
  // beta_Sh = shoulder_length_per_height * body_height and shoulder_length is ignored.
  double body_height = 0.0;
  double shoulder_length_per_height = 0.258;
  // Table II leaves lambda_1..5 "implementation-specific"; ours, for a hand of ARMAR-III's size:
  // Hold (Hd = G-Pr * Gamma(d_x - lambda_1)): something to hold on to runs on for at least three
  // hand breadths, so the hand can slide along it — 0.30 m.
  double lambda1 = 0.30;
  // Lift (Lf = G-Pr * not(d_x > lambda_2) * not(d_z > lambda_3)): what one hand lifts is at most
  // a shoulder length long and 0.30 m deep.
  double lambda2 = 0.40;
  double lambda3 = 0.30;
  // Push (Ps = G-Pl * not(d_x > lambda_4) * not(d_y > lambda_5)): a pushable object's face fits
  // within 0.5 m x 0.5 m (a door or a wall is leaned on, not pushed).
  double lambda4 = 0.50;
  double lambda5 = 0.50;

  // beta_Sh, from body_height when given.
  double shoulder() const {
    return body_height > 0.0 ? shoulder_length_per_height * body_height : shoulder_length;
  }

  template <class Visitor>
  void visit(Visitor& v) {
    v("name", name, "embodiment name");
    v("hand_length", hand_length, "beta_L, hand length [m] (Table I)");
    v("hand_breadth", hand_breadth, "beta_B, hand breadth [m]");
    v("hand_span", hand_span, "beta_S, hand span [m]");
    v("shoulder_length", shoulder_length, "beta_Sh, shoulder length [m] (ignored when body_height > 0)");
    v("body_height", body_height, "H [m]: beta_Sh = shoulder_length_per_height * H when > 0");
    v("shoulder_length_per_height", shoulder_length_per_height, "beta_Sh / H (Table I: 0.258)");
    v("lambda1", lambda1, "Hold: minimum extent along the hand's x [m]");
    v("lambda2", lambda2, "Lift: maximum extent along x [m]");
    v("lambda3", lambda3, "Lift: maximum extent along z (depth) [m]");
    v("lambda4", lambda4, "Push: maximum extent along x [m]");
    v("lambda5", lambda5, "Push: maximum extent along y [m]");
  }
};

// Throws InvalidInput naming the embodiment and field when a length is not a positive number.
void validate(const Embodiment& e);

// `name_or_path`: a YAML file, or the name of a shipped one (human, armar3, armar4) looked up in
// `directory` (default: the embodiments/ folder of the source tree this was built from).
Embodiment load_embodiment(const std::string& name_or_path, const std::string& directory = "");
// The folder of the shipped embodiment files.
std::string embodiment_directory();

}  // namespace afford::affordance_hierarchy
