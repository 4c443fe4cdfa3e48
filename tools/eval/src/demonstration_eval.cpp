#include "demonstration_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "afford/demonstration_learning/synthetic.hpp"

namespace afford::eval {

int evaluate_demonstration_synthetic(const DemonstrationEvalOptions& options) {
  namespace dl = demonstration_learning;
  const dl::SyntheticWorldParams world_params;
  const dl::HandModel hand;
  double ari_sum = 0.0, heldout_sum = 0.0, baseline_sum = 0.0;
  int learned_hits = 0, naive_hits = 0, attempts = 0;
  std::vector<double> train_seconds;
  for (int seed = 1; seed <= options.seeds; ++seed) {
    const dl::SyntheticWorld world = dl::make_world(world_params, static_cast<std::uint64_t>(seed));
    dl::ModelParams params;  // the paper's A = 10, Q = 6, burn-in 200, lag 10, 10 samples
    params.seed = static_cast<std::uint64_t>(seed);
    const auto start = std::chrono::steady_clock::now();
    const dl::Model model = dl::Model::train(world.train, params);
    train_seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    double ari = 0.0;
    for (const auto& s : model.samples()) ari += dl::adjusted_rand_index(s.assignment, world.planted);
    ari /= model.samples().size();
    std::mt19937_64 rng(1000 + seed);
    int learned = 0, naive = 0, tries = 0;
    for (const auto& object : world.test_objects) {
      const auto blob =
          dl::blob_feature(object, world_params.focal, world_params.depth, world_params.blob_noise, rng);
      for (const auto& c : model.propose(blob, options.candidates, rng))
        learned += dl::grasp_succeeds(object, c.position, c.orientation, hand);
      for (const auto& c :
           dl::naive_candidates(blob, world_params.focal, world_params.depth, options.candidates, rng))
        naive += dl::grasp_succeeds(object, c.position, c.orientation, hand);
      tries += options.candidates;
    }
    double heldout = 0.0, baseline = 0.0;
    for (const auto& d : world.test) {
      heldout += model.predictive_log_likelihood(d);
      baseline += dl::naive_log_likelihood(d, world_params.focal, world_params.depth, params.orientations);
    }
    heldout /= world.test.size();
    baseline /= world.test.size();
    int used = 0;
    for (const auto& a : model.samples().back().affordances) used += a.count > 0;
    std::printf(
        "seed %d: %zu training demonstrations of %zu objects, %d affordances in use, ARI %.3f; learned "
        "%d/%d, "
        "naive %d/%d; held-out log-likelihood %.2f vs baseline %.2f; trained in %.2f s\n",
        seed, world.train.size(), model.objects().size(), used, ari, learned, tries, naive, tries, heldout,
        baseline, train_seconds.back());
    ari_sum += ari;
    heldout_sum += heldout;
    baseline_sum += baseline;
    learned_hits += learned;
    naive_hits += naive;
    attempts += tries;
  }
  std::sort(train_seconds.begin(), train_seconds.end());
  const nlohmann::json result = {{"ari", ari_sum / options.seeds},
                                 {"learned_success", static_cast<double>(learned_hits) / attempts},
                                 {"naive_success", static_cast<double>(naive_hits) / attempts},
                                 {"learned_hits", learned_hits},
                                 {"naive_hits", naive_hits},
                                 {"attempts", attempts},
                                 {"heldout_loglik", heldout_sum / options.seeds},
                                 {"baseline_loglik", baseline_sum / options.seeds},
                                 {"train_s_median", train_seconds[train_seconds.size() / 2]},
                                 {"seeds", options.seeds}};
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace afford::eval
