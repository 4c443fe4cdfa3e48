// Demonstration learning: the collapsed Gibbs sampler's cost per data point per affordance (the
// paper's O(MNA) per sample), the Dimroth-Watson EM, and proposing 6 grasps for a novel object.
//   build/bin/bench_demonstration --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "afford/demonstration_learning/synthetic.hpp"

namespace {

namespace dl = afford::demonstration_learning;

const dl::SyntheticWorld& world() {
  static const dl::SyntheticWorld w = dl::make_world({}, 1);
  return w;
}

// One chain of 200 sweeps, every 10th stored, A from the argument; the canonical orientations are
// fitted once outside the loop (BM_OrientationEm times them). The sequential initialization (one
// more sweep's work) is inside.
void BM_GibbsSweep(benchmark::State& state) {
  dl::ModelParams p;
  p.affordances = static_cast<int>(state.range(0));
  p.burn_in = 100;
  p.lag = 10;
  p.samples = 10;
  p.chains = 1;
  const int sweeps = p.burn_in + p.lag * p.samples;
  std::vector<Eigen::Quaterniond> q;
  for (const auto& d : world().train) q.push_back(d.hand_orientation);
  const dl::OrientationMixture canonical = dl::fit_orientation_mixture(q, dl::MixtureParams{});
  const std::size_t n = world().train.size();
  for (auto _ : state) benchmark::DoNotOptimize(dl::Model::train(world().train, p, {}, &canonical));
  // kIsRate | kInvert gives seconds per update; the counters are reported in those units.
  const double updates = static_cast<double>(state.iterations()) * sweeps * n * p.affordances;
  state.counters["s_per_datum_affordance"] =
      benchmark::Counter(updates, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["s_per_sweep"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * sweeps,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_GibbsSweep)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OrientationEm(benchmark::State& state) {
  std::vector<Eigen::Quaterniond> q;
  for (const auto& d : world().train) q.push_back(d.hand_orientation);
  dl::MixtureParams p;
  for (auto _ : state) benchmark::DoNotOptimize(dl::fit_orientation_mixture(q, p));
}
BENCHMARK(BM_OrientationEm)->Unit(benchmark::kMillisecond);

void BM_Propose6(benchmark::State& state) {
  const dl::Model model = dl::Model::train(world().train, dl::ModelParams{});
  std::mt19937_64 rng(1);
  const auto blob = world().test.front().blob;
  for (auto _ : state) benchmark::DoNotOptimize(model.propose(blob, 6, rng));
}
BENCHMARK(BM_Propose6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
