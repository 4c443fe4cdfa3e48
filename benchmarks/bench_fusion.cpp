// Hypothesis fusion: one step of 100-5000 tracked hypotheses against as many observations; the
// grouping of a synthetic scene's hierarchy samples into actions, and a fusion step at that size.
//   build/bin/bench_fusion --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <map>
#include <random>

#include "afford/affordance_hierarchy/actions.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/hypothesis_fusion/fusion.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/source.hpp"
#include "afford/tools/extraction_samples.hpp"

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

// The hierarchy's samples of one frame of a synthetic scene (Table II for ARMAR-III on what
// perception finds), noisy frames from its camera, in the world frame.
struct SceneSamples {
  std::vector<afford::affordance_hierarchy::Extraction> extractions;
  std::vector<std::vector<hf::AffordanceSample>> frames;  // the actions' samples
  Pose3 X_WC;
};

constexpr std::size_t kFrames = 12;

const SceneSamples& scene_samples(const std::string& name) {
  static std::map<std::string, SceneSamples> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  namespace ah = afford::affordance_hierarchy;
  static const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Extractor extractor(hierarchy, ah::load_embodiment("armar3"));
  afford::scene_source::SceneSourceParams source_params;
  source_params.scene = name;
  afford::scene_source::FrameSource source(source_params);
  afford::perception::PerceptionParams pp;
  pp.up = {0, 0, 1};
  afford::perception::PerceptionPipeline pipeline(pp);
  SceneSamples out;
  out.X_WC = source.X_WC();
  for (std::size_t f = 0; f < kFrames; ++f) {
    const auto cloud = afford::cloud::decode(source.frame(f).cloud);
    afford::perception::PerceptionFrame frame;
    pipeline.process(cloud, std::nullopt, source.X_WC(), frame);
    out.extractions.emplace_back();
    ah::Extraction& extraction = out.extractions.back();
    extractor.extract(frame.primitives, extraction);
    std::vector<ah::Action> actions;
    ah::group_actions(extraction, ah::ActionParams{}, actions);
    std::vector<std::uint32_t> ids(frame.primitives.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    out.frames.emplace_back();
    afford::tools::samples_from_extraction(extraction, ids, 0, out.frames.back(), &actions);
  }
  return cache.emplace(name, std::move(out)).first->second;
}

const char* kScenes[] = {"valve", "table", "wall", "staircase", "clutter"};

// A frame's hierarchy samples (every label everywhere, no action radius: 0.6-0.9 M) grouped into
// actions, as the hierarchy node does before publishing.
void BM_GroupActions(benchmark::State& state) {
  const SceneSamples& scene = scene_samples(kScenes[state.range(0)]);
  std::vector<afford::affordance_hierarchy::Action> out;
  afford::affordance_hierarchy::ActionGrouper grouper;  // buffers kept, as in the node
  for (auto _ : state) {
    grouper.group(scene.extractions[0], out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(kScenes[state.range(0)]);
  state.counters["samples"] = double(scene.extractions[0].affordances.size());
  state.counters["actions"] = double(out.size());
  state.counters["published"] = double(scene.frames[0].size());
}
BENCHMARK(BM_GroupActions)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

// One fusion step of a scene's actions against the hypotheses of the frames before (the
// grouping not included: BM_GroupActions).
void BM_FusionStepScene(benchmark::State& state) {
  const SceneSamples& scene = scene_samples(kScenes[state.range(0)]);
  std::vector<std::vector<hf::ActionObservation>> frames(scene.frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f)
    hf::observations_from_samples(scene.frames[f], Pose3(), frames[f]);
  hf::Fusion fusion{hf::FusionParams{}};
  double t = 0.0;
  for (std::size_t f = 0; f < frames.size(); ++f) fusion.step(t += 1.0 / 30.0, frames[f], scene.X_WC);
  std::size_t f = 0;
  for (auto _ : state) {
    const auto stats = fusion.step(t += 1.0 / 30.0, frames[f++ % frames.size()], scene.X_WC);
    benchmark::DoNotOptimize(stats.matched);
  }
  state.SetLabel(kScenes[state.range(0)]);
  state.counters["observations"] = double(frames[0].size());
  state.counters["hypotheses"] = double(fusion.hypotheses().size());
}
BENCHMARK(BM_FusionStepScene)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
