// Actions: the connected regions of an extraction's samples that a robot would call one action.
//
// The hierarchy evaluates every label at every sample of S_red (eq. 19), 3 cm apart and at four
// turns about the grasp axis: a table top gives thousands of support samples, a frame hundreds
// of thousands of bimanual pairs. A consumer tracks and chooses among actions, not samples: "lean
// on that wall", "grasp that edge". An action is
//   unimanual: the samples of one label on one primitive that are connected, two samples being
//              neighbours when they lie within link_factor sampling steps of each other and their
//              grasp axes (z) are at most link_angle apart (so the grid's diagonals link, and a
//              box's faces stay apart). The turns about the grasp axis at one place are one
//              action: a consumer chooses among them by its samples, as reachability does over
//              the free rotation of Table I;
//   bimanual:  the pairs of one label on one primitive whose first hands lie in one connected
//              region of that label's hand poses and whose second hands lie in one (a pair
//              family: both hands' regions).
// Each action keeps a few samples to act on: its most certain one first, then, among those within
// certainty_tier of it, each time the one farthest from those kept (spread over the region, so a
// consumer that needs a place at some height or within reach finds one).
#pragma once

#include <cstdint>
#include <vector>

#include "afford/affordance_hierarchy/extraction.hpp"

namespace afford::affordance_hierarchy {

struct ActionParams {
  double link_factor = 1.6;      // neighbours lie within this many sampling steps (diagonal: 1.41)
  double link_angle = 0.8;       // [rad] with grasp axes at most this apart (46 deg)
  std::size_t max_samples = 24;  // samples kept per action
  double certainty_tier = 0.1;   // kept samples are at most this much less certain than the best

  template <class Visitor>
  void visit(Visitor& v) {
    v("link_factor", link_factor, "samples within this many sampling steps (and rotated alike) are one action");
    v("link_angle", link_angle, "neighbouring samples of one action have grasp axes at most this apart [rad]");
    v("max_samples", max_samples, "samples an action keeps (its most certain, spread over its region)");
    v("certainty_tier", certainty_tier, "kept samples are at most this much less certain than the best");
  }
  // Throws InvalidInput naming the first parameter out of range.
  void validate() const;
};

struct Action {
  std::uint32_t label = 0;             // index into the extraction's labels
  std::uint32_t primitive = 0;
  bool bimanual = false;
  std::uint32_t size = 0;              // samples in the region
  std::vector<std::uint32_t> samples;  // indices into the extraction's affordances: the kept, best first
};

// The actions of `extraction`, in the order of their first sample. Samples at poses sampled
// without a step (PoseSample::step 0, such as patch frames) are actions of their own. With
// `focus` (a pending task's region, world), an action that reaches into it keeps samples from
// inside it only.
void group_actions(const Extraction& extraction, const ActionParams& params, std::vector<Action>& out,
                   const Eigen::AlignedBox3d* focus = nullptr);

}  // namespace afford::affordance_hierarchy
