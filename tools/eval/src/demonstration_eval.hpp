// afford_eval demonstration --synthetic: the demonstration paper's experiment (VI) in the
// synthetic grasping world: train on demonstrated objects, propose 6 grasps for each novel object,
// judge them with the grasp oracle, beside the paper's naive model.
#pragma once

#include <cstdint>

namespace afford::eval {

struct DemonstrationEvalOptions {
  int seeds = 5;
  int candidates = 6;  // per test object, as the paper's
};

// Prints one line per seed and, last, one JSON object: ari, learned_success, naive_success,
// learned_hits, naive_hits, attempts, heldout_loglik, baseline_loglik, train_s_median.
int evaluate_demonstration_synthetic(const DemonstrationEvalOptions& options);

}  // namespace afford::eval
