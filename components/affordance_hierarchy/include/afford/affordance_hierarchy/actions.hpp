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
#include <unordered_map>
#include <utility>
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
    v("link_factor", link_factor,
      "samples within this many sampling steps (and rotated alike) are one action");
    v("link_angle", link_angle,
      "neighbouring samples of one action have grasp axes at most this apart [rad]");
    v("max_samples", max_samples, "samples an action keeps (its most certain, spread over its region)");
    v("certainty_tier", certainty_tier, "kept samples are at most this much less certain than the best");
  }
  // Throws InvalidInput naming the first parameter out of range.
  void validate() const;
};

struct Action {
  std::uint32_t label = 0;  // index into the extraction's labels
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

// group_actions with its working memory kept from call to call: a component that groups every
// frame reuses its buffers (per-pose, per-affordance and per-link arrays) once they have grown
// to the scene.
class ActionGrouper {
 public:
  explicit ActionGrouper(const ActionParams& params = {});
  void group(const Extraction& extraction, std::vector<Action>& out,
             const Eigen::AlignedBox3d* focus = nullptr);
  const ActionParams& params() const { return params_; }

 private:
  struct Cell {  // a run of poses of one grid in one cell of the neighbour hash
    std::uint64_t key = 0;
    std::uint32_t grid = 0, first = 0, count = 0;
  };
  struct Entry {  // a site in the neighbour hash, and its first pose
    std::uint64_t key;
    std::uint32_t grid, site, pose;
  };
  void link_sites(const Extraction& extraction);
  // group()'s stages, per label's affordances [begin, end) of by_label_.
  std::pair<const std::uint32_t*, const std::uint32_t*> neighbours(std::uint32_t site) const;
  bool unimanual_regions(const Extraction& ex, const std::uint32_t* begin, const std::uint32_t* end);
  void bimanual_families(const Extraction& ex, const std::uint32_t* begin, const std::uint32_t* end);
  void collect_actions(const Extraction& ex, std::vector<Action>& out, const Eigen::AlignedBox3d* focus);
  const Cell* find(std::uint32_t grid, std::uint64_t key) const;
  void keep_samples(const Extraction& extraction, const Eigen::AlignedBox3d* focus,
                    std::vector<std::uint32_t>& kept);

  ActionParams params_;
  // Each pose's site; the sites linked to each site with a larger index (links are symmetric),
  // compressed rows.
  std::vector<std::uint32_t> site_of_, next_start_, next_;
  std::vector<Eigen::Vector3d> site_z_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links_;
  std::vector<Entry> entries_, by_cell_;
  std::vector<Cell> table_;
  // Affordances by label, and by action, compressed rows.
  std::vector<std::uint32_t> label_start_, by_label_, action_start_, by_action_;
  std::vector<std::uint32_t> region_, at_, site_parent_, rank_, touched_, family_table_, action_of_, fill_;
  std::vector<std::uint32_t> members_, tier_;
  std::vector<Eigen::Vector3d> tier_at_;
  std::vector<double> nearest_;
  std::unordered_map<std::uint64_t, std::uint32_t> family_;  // pair families when too many for a table
};

}  // namespace afford::affordance_hierarchy
