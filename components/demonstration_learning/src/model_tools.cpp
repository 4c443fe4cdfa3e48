#include "afford/demonstration_learning/model_tools.hpp"

#include <fstream>

#include <fmt/format.h>

#include "afford/common/error.hpp"
#include "afford/common/log.hpp"
#include "afford/demonstration_learning/demonstrations.hpp"
#include "afford/demonstration_learning/synthetic.hpp"

namespace afford::demonstration_learning {

Model train_model_files(const std::vector<std::string>& demonstration_files, const ModelParams& params,
                        const std::string& out_path) {
  auto log = log::get("demonstration_learning");
  std::vector<Demonstration> data;
  for (const auto& file : demonstration_files) {
    std::vector<LineError> errors;
    const auto read = read_demonstrations(file, errors);
    for (const auto& e : errors) log->warn("{}", e.message);
    log->info("{}: {} demonstrations ({} lines skipped)", file, read.size(), errors.size());
    data.insert(data.end(), read.begin(), read.end());
  }
  int last = -1;
  Model model = Model::train(data, params, [&](const TrainingProgress& p) {
    const int pct = 100 * p.sweep / p.sweeps;
    if (pct / 10 != last / 10 || p.sweep == p.sweeps) {
      last = pct;
      log->info("chain {}/{}: sweep {}/{} ({}%), {} affordances in use, sum log p {:.1f}", p.chain + 1,
                p.chains, p.sweep, p.sweeps, pct, p.used_affordances, p.log_likelihood);
    }
  });
  model.save(out_path);
  int used = 0;
  for (const auto& a : model.samples().back().affordances) used += a.count > 0;
  log->info("wrote {}: {} objects, {} demonstrations, {} of {} affordances in use, {} samples (chain {})",
            out_path, model.objects().size(), data.size(), used, params.affordances, model.samples().size(),
            model.chain() + 1);
  return model;
}

std::size_t write_synthetic_demonstrations(const std::string& out_path, std::uint64_t seed) {
  const SyntheticWorldParams params;
  const auto world = make_world(params, seed);
  std::ofstream out(out_path);
  require_input(out.good(), fmt::format("cannot write '{}'", out_path));
  out << "# object_id b00 b01 b10 b11 cx cy cz px py pz qx qy qz qw  (synthetic grasping world, seed " << seed
      << ")\n";
  for (const auto& d : world.train) out << format_demonstration(d) << "\n";
  require_input(out.good(), fmt::format("writing '{}' failed", out_path));
  log::get("demonstration_learning")
      ->info("wrote {} demonstrations of {} objects to {}", world.train.size(),
             params.train_per_family * default_families().size(), out_path);
  return world.train.size();
}

}  // namespace afford::demonstration_learning
