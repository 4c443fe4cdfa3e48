// The whole affordance hierarchy (Table II, bimanual pairs included) on the primitives perception
// finds in real 640x480 frames (mOSD learn, ../shared/data or $AFFORD_DATA_DIR), ARMAR-III, one
// thread; and the extraction becoming afford_msgs/Affordance messages, bounded by the node's
// max_published (20000) or all of them (max 0). Run: build/bin/bench_affordances
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "afford/affordance_hierarchy/affordance_messages.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "test_support.hpp"

namespace {

namespace ah = afford::affordance_hierarchy;

const std::vector<afford::domain::Primitive>* mosd_primitives(benchmark::State& state) {
  static std::map<std::string, std::vector<afford::domain::Primitive>> cache;
  const char* frames[] = {"learn0.pcd", "learn20.pcd", "learn40.pcd"};
  const std::string name = frames[state.range(0)];
  if (!cache.count(name)) {
    const auto file = afford::test::data_dir() / "mosd" / "learn" / name;
    if (!std::filesystem::exists(file)) {
      state.SkipWithError(("no real data at " + file.string()).c_str());
      return nullptr;
    }
    const auto cloud = afford::cloud::decode(afford::scene_source::read_cloud_file(file.string()));
    afford::perception::PerceptionPipeline pipeline;
    afford::perception::PerceptionFrame frame;
    pipeline.process(cloud, std::nullopt, afford::geometry::Pose3(), frame);
    cache[name] = frame.primitives;
  }
  state.SetLabel(name);
  return &cache[name];
}

// Table II's hierarchy for ARMAR-III.
const ah::Extractor& armar3_extractor() {
  static const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  static const ah::Extractor extractor(hierarchy, ah::load_embodiment("armar3"));
  return extractor;
}

void BM_WholeHierarchy(benchmark::State& state) {
  const auto* primitives = mosd_primitives(state);
  if (primitives == nullptr) return;
  const ah::Extractor& extractor = armar3_extractor();
  ah::Extraction out;
  for (auto _ : state) {
    extractor.extract(*primitives, out);
    benchmark::DoNotOptimize(out.affordances.data());
  }
  const ah::ExtractionStats& stats = out.stats;
  state.counters["primitives"] = double(primitives->size());
  state.counters["samples"] = double(stats.samples);
  state.counters["pairs_evaluated"] = double(stats.pairs_evaluated);
  state.counters["pairs_skipped_by_cap"] = double(stats.pairs_skipped_by_cap);
  state.counters["pair_samples"] = double(stats.pair_samples);
  state.counters["affordances"] = double(out.affordances.size());
  state.counters["samples_per_s"] =
      benchmark::Counter(double(stats.samples), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["pairs_per_s"] =
      benchmark::Counter(double(stats.pairs_evaluated), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_WholeHierarchy)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// Arguments: the frame, and the maximum (0: every candidate becomes a message).
void BM_AffordanceMessages(benchmark::State& state) {
  const auto* primitives = mosd_primitives(state);
  if (primitives == nullptr) return;
  const ah::Extractor& extractor = armar3_extractor();
  ah::Extraction extraction;
  extractor.extract(*primitives, extraction);
  std::vector<std::uint32_t> ids(primitives->size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
  const std::vector<ah::SourceExtraction> sources = {{0, &extraction, &ids}};
  afford_msgs::msg::AffordanceArray out;
  std::size_t dropped = 0;
  for (auto _ : state) {
    dropped = ah::to_msg(sources, "armar3", std::size_t(state.range(1)), out);
    benchmark::DoNotOptimize(out.affordances().data());
  }
  state.counters["candidates"] = double(extraction.affordances.size());
  state.counters["messages"] = double(out.affordances().size());
  state.counters["poses"] = double(out.poses().size());
  state.counters["dropped"] = double(dropped);
  // What goes on the wire (CDR), and about what it was when every affordance carried its own
  // poses (7 doubles each) and embodiment string instead of indices into the table (alignment
  // padding aside).
  const double wire = double(afford_msgs::msg::AffordanceArray::getCdrSerializedSize(out));
  const double name = 4.0 + double(out.embodiment().size()) + 1.0;
  double without = wire - (4.0 + 56.0 * double(out.poses().size())) - name;
  for (const auto& a : out.affordances()) {
    const double n = double(a.pose_indices().size());
    without += (4.0 + 56.0 * n) + name - (4.0 + 4.0 * n);
  }
  state.counters["wire_MB"] = wire / 1e6;
  state.counters["wire_MB_without_table"] = without / 1e6;
}
BENCHMARK(BM_AffordanceMessages)
    ->ArgsProduct({{0, 1, 2}, {20000, 0}})
    ->ArgNames({"frame", "max"})
    ->Unit(benchmark::kMillisecond);

// The synthetic scenes as the pipeline sees them (world-frame primitives of the first frame), the
// robot at the pipeline's default stance (0.45, 0): everything in view, or full resolution only
// within the action radius (2.5 m, the pipeline's default) and nothing beyond. Arguments: the
// scene (valve, wall, staircase, ladder) and the radius in cm (0: everywhere).
void BM_ActionRadius(benchmark::State& state) {
  static std::map<int, std::vector<afford::domain::Primitive>> cache;
  const char* scenes[] = {"valve", "wall", "staircase", "ladder"};
  const int scene = int(state.range(0));
  if (!cache.count(scene)) {
    afford::scene_source::SceneSourceParams params;
    params.scene = scenes[scene];
    afford::scene_source::FrameSource source(params);
    const auto cloud = afford::cloud::decode(source.frame(0).cloud);
    afford::perception::PerceptionPipeline pipeline;
    afford::perception::PerceptionFrame frame;
    pipeline.process(cloud, source.frame(0).linear_acceleration_C, source.X_WC(), frame);
    cache[scene] = frame.primitives;
  }
  const auto& primitives = cache[scene];
  ah::ExtractionParams params;
  params.action_radius = double(state.range(1)) / 100.0;
  static const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  const ah::Extractor extractor(hierarchy, ah::load_embodiment("armar3"), params);
  ah::Extraction out;
  for (auto _ : state) {
    extractor.extract(primitives, out, {}, Eigen::Vector2d(0.45, 0.0));
    benchmark::DoNotOptimize(out.affordances.data());
  }
  state.SetLabel(scenes[scene]);
  state.counters["primitives"] = double(primitives.size());
  state.counters["samples"] = double(out.stats.samples);
  state.counters["pair_samples"] = double(out.stats.pair_samples);
  state.counters["affordances"] = double(out.affordances.size());
}
BENCHMARK(BM_ActionRadius)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 250}})
    ->ArgNames({"scene", "radius_cm"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
