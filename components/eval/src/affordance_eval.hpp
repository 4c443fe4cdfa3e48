// `afford_eval affordances`: the affordance hierarchy on perceived primitives, scored against the
// synthetic scenes' expected affordances and mOSD's labelled tabletop frames.
#pragma once

#include <string>

namespace afford::eval {

struct AffordanceEvalOptions {
  std::string embodiment = "armar3";
  double threshold = 0.7;  // poses with certainty >= 0.7 are scored
  // On a pose: within this distance of the object's surface [m] — the 1 cm edge inset plus a
  // primitive's extent and fit error of about a centimetre at 1-2 m.
  double on_object_tolerance = 0.02;
};

// Each built-in scene through perception and the hierarchy; per label precision and recall.
// Last line: one JSON object. Returns the exit code.
int evaluate_affordances_synthetic(const AffordanceEvalOptions& options);
// mOSD-format labelled PCDs: support on the table, a grasp on every object that fits the hand,
// no grasp inside the table top. Last line: one JSON object.
int evaluate_affordances_mosd(const std::string& dir, const AffordanceEvalOptions& options);

}  // namespace afford::eval
