// `afford_eval affordances`: the affordance hierarchy on perceived primitives, scored against the
// synthetic scenes' expected affordances and mOSD's labelled tabletop frames.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace afford::eval {

struct AffordanceEvalOptions {
  std::string embodiment = "armar3";
  double threshold = 0.7;  // poses with certainty >= 0.7 are scored
  // On a pose: within this distance of the object's surface [m] — the 1 cm edge inset plus a
  // primitive's extent and fit error of about a centimetre at 1-2 m.
  double on_object_tolerance = 0.02;
  // mOSD: 'frame category' per line (perception_eval.hpp); frames of box-only categories are
  // also tallied on their own. Empty: none.
  std::string categories_file;
};

// Where the prismatic grasps (G-Pr >= threshold) of mOSD frames lie: on a labelled object; on
// the table within 10 cm of its rim (a pixel neither table nor object); elsewhere on the table;
// or on nothing labelled, either in free space the camera saw through (a surface 2 cm or more
// beyond the pose at its pixel) or hidden (behind what was seen, or where depth is missing).
struct PrismaticTally {
  std::size_t poses = 0, on_objects = 0, on_table_rim = 0, inside_table = 0, in_free_space = 0, hidden = 0;
};

struct MosdAffordanceScores {
  std::size_t frames = 0, box_frames = 0, support_on_table = 0, frames_with_grasp_inside_table = 0;
  std::size_t graspable_objects = 0, grasped_objects = 0;
  PrismaticTally prismatic, prismatic_box_frames;
  std::vector<double> milliseconds;  // the hierarchy's, per frame
};

// The mOSD frames (files) through perception and the hierarchy.
MosdAffordanceScores score_affordances_mosd(const std::vector<std::string>& files,
                                            const AffordanceEvalOptions& options);

// Each built-in scene through perception and the hierarchy; per label precision and recall.
// Last line: one JSON object. Returns the exit code.
int evaluate_affordances_synthetic(const AffordanceEvalOptions& options);
// mOSD-format labelled PCDs: support on the table, a grasp on every object that fits the hand,
// no grasp inside the table top. Last line: one JSON object.
int evaluate_affordances_mosd(const std::string& dir, const AffordanceEvalOptions& options);

}  // namespace afford::eval
