// Hypothesis fusion: one step of 1000 tracked hypotheses against 1000 observations, and the
// grouping of a hierarchy frame's samples.
//   build/bin/bench_fusion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>

#include "afford/hypothesis_fusion/fusion.hpp"

namespace {

namespace hf = afford::hypothesis_fusion;
using afford::geometry::Pose3;
using Eigen::Vector3d;

// `n` actions spread over a 2 m x 2 m x 1 m volume (about 13 cm apart on average), each observed
// every frame with 5 mm / 0.05 rad noise; `sets` noisy frames are drawn beforehand.
struct Scene {
  std::vector<Pose3> truth;
  std::vector<std::vector<hf::ActionObservation>> frames;
  Scene(std::size_t n, std::size_t sets) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> g(0.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      truth.emplace_back(afford::geometry::so3_exp(Vector3d(g(rng), g(rng), g(rng))),
                         Vector3d(2.0 * u(rng), 2.0 * u(rng), u(rng)));
    }
    for (std::size_t s = 0; s < sets; ++s) {
      std::vector<hf::ActionObservation> obs;
      for (const auto& X : truth) {
        afford::geometry::Vector6d v;
        for (int k = 0; k < 3; ++k) v[k] = 0.05 * g(rng);
        for (int k = 3; k < 6; ++k) v[k] = 0.005 * g(rng);
        hf::ActionObservation o;
        o.X_WA = afford::geometry::plus_r3so3(X, v);
        o.affordances.push_back({"G-Pr", 0.9, 0});
        o.X_AE.push_back(Pose3());
        obs.push_back(std::move(o));
      }
      frames.push_back(std::move(obs));
    }
  }
};

void BM_FusionStep(benchmark::State& state) {
  const std::size_t n = std::size_t(state.range(0));
  const Scene scene(n, 16);
  hf::Fusion fusion{hf::FusionParams{}};
  double t = 0.0;
  for (int warm = 0; warm < 10; ++warm) fusion.step(t += 1.0 / 30.0, scene.frames[std::size_t(warm) % 16]);
  std::size_t f = 0, matched = 0, steps = 0;
  for (auto _ : state) {
    const auto stats = fusion.step(t += 1.0 / 30.0, scene.frames[f++ % 16]);
    matched += stats.matched, ++steps;
  }
  state.counters["hypotheses"] = double(fusion.hypotheses().size());
  state.counters["matched_per_step"] = double(matched) / double(std::max<std::size_t>(1, steps));
}
BENCHMARK(BM_FusionStep)->Arg(100)->Arg(1000)->Arg(5000)->Unit(benchmark::kMillisecond);

// A hierarchy frame's worth of samples (20000, two labels per pose) grouped into observations.
void BM_GroupSamples(benchmark::State& state) {
  const Scene scene(10000, 1);
  std::vector<hf::AffordanceSample> samples;
  for (const auto& o : scene.frames[0]) {
    samples.push_back({"G-Pr", 0, 0.9, {1}, {o.X_WA}});
    samples.push_back({"Hd", 0, 0.8, {1}, {o.X_WA}});
  }
  std::vector<hf::ActionObservation> out;
  for (auto _ : state) {
    out.clear();
    hf::group_samples(samples, Pose3(), out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["observations"] = double(out.size());
}
BENCHMARK(BM_GroupSamples)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
