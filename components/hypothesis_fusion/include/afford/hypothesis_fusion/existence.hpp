// Existence certainty of one affordance of a hypothesis: the 2-state continuous-density HMM of the
// fusion paper (III-C.2). States S1 "exists", S2 "does not exist"; a hypothesis can only vanish:
//   pi = (1, 0),  A = [[a11, 1 - a11], [0, 1]],  B = [[p, 1 - p], [1 - b22, b22]],
// with the observation symbols o1 "observed" and o2 "not observed". When the hypothesis is
// observed, p is the correspondence certainty of that observation (times the observed
// certainty of the affordance); when it should have been seen and was not, p is the detection
// probability a visible, existing affordance has. The forward algorithm (scaled) gives
// p_E = alpha_t(S1) / (alpha_t(S1) + alpha_t(S2)).
// With a11 = 0.9 and b22 = 0.5 a hypothesis observed every frame settles at p_E = 0.889; the
// detection probability 0.8 keeps it above 0.5 through one missed frame (0.62), takes it below
// after two (0.33) and under the removal threshold 0.01 after six (0.008). (0.9 would drop a
// well-established hypothesis to 0.44 on a single miss.)
#pragma once

namespace afford::hypothesis_fusion {

struct ExistenceParams {
  double a11 = 0.9;
  double b22 = 0.5;
  double detection_probability = 0.8;

  template <class Visitor>
  void visit(Visitor& v) {
    v("a11", a11, "HMM: probability that an existing affordance still exists one frame later (paper: 0.9)");
    v("b22", b22, "HMM: probability that a non-existing affordance is not observed (paper: 0.5)");
    v("detection_probability", detection_probability,
      "HMM: p of B for a frame that should have shown the affordance and did not");
  }
};

class Existence {
 public:
  // pi = (1, 0) followed by the creating observation o1: alpha_1 = (p, 0), p_E = 1.
  Existence() = default;

  // One forward step with symbol o1 (`observed`) or o2 and the emission parameter p in [0, 1].
  // Returns the new p_E.
  double step(bool observed, double p, const ExistenceParams& params) {
    const double predicted_exists = alpha_[0] * params.a11;
    const double predicted_not = alpha_[0] * (1.0 - params.a11) + alpha_[1];
    const double b_exists = observed ? p : 1.0 - p;
    const double b_not = observed ? 1.0 - params.b22 : params.b22;
    double exists = predicted_exists * b_exists, not_exists = predicted_not * b_not;
    const double sum = exists + not_exists;
    if (sum <= 0.0) {  // p = 0 observed from a certain S1: the model says this cannot happen
      exists = 0.0, not_exists = 1.0;
    } else {
      exists /= sum, not_exists /= sum;
    }
    alpha_[0] = exists, alpha_[1] = not_exists;
    return exists;
  }

  double probability() const { return alpha_[0]; }

  // The state after a restart: the forward variables are normalized, so p_E is all there is.
  static Existence with_probability(double p) {
    Existence e;
    e.alpha_[0] = p, e.alpha_[1] = 1.0 - p;
    return e;
  }

 private:
  double alpha_[2] = {1.0, 0.0};
};

}  // namespace afford::hypothesis_fusion
