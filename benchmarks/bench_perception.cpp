// Perception stages on real 640x480 frames (mOSD learn, ../shared/data or $AFFORD_DATA_DIR), one
// thread. Run: build/bin/bench_perception. The PCL baselines (OrganizedMultiPlaneSegmentation,
// RegionGrowing + SAC) are still to come with the rest of issue 3.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "afford/perception/curved_primitives.hpp"
#include "afford/perception/depth_model.hpp"
#include "afford/perception/plane_segmentation.hpp"
#include "afford/perception/temporal_fusion.hpp"
#include "afford/scene_source/readers.hpp"
#include "test_support.hpp"

namespace {

const afford::cloud::Cloud* mosd_frame(benchmark::State& state, const char* name) {
  static std::map<std::string, afford::cloud::Cloud> cache;
  if (!cache.count(name)) {
    const auto file = afford::test::data_dir() / "mosd" / "learn" / name;
    if (!std::filesystem::exists(file)) {
      state.SkipWithError(("no real data at " + file.string()).c_str());
      return nullptr;
    }
    cache[name] = afford::cloud::decode(afford::scene_source::read_cloud_file(file.string()));
  }
  return &cache[name];
}

void BM_PlaneSegmentationMosd(benchmark::State& state) {
  const char* frames[] = {"learn0.pcd", "learn20.pcd", "learn40.pcd"};
  const auto* cloud = mosd_frame(state, frames[state.range(0)]);
  if (cloud == nullptr) return;
  const afford::perception::PlaneSegmenter segmenter;
  afford::perception::PlaneSegmentation out;
  for (auto _ : state) {
    segmenter.segment(*cloud, out);
    benchmark::DoNotOptimize(out.planes.data());
  }
  state.counters["planes"] = double(out.planes.size());
}
BENCHMARK(BM_PlaneSegmentationMosd)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// Planes, then cylinders and spheres: the whole frame as far as perception goes today.
void BM_PlanesAndCurvedMosd(benchmark::State& state) {
  const char* frames[] = {"learn0.pcd", "learn20.pcd", "learn40.pcd"};
  const auto* cloud = mosd_frame(state, frames[state.range(0)]);
  if (cloud == nullptr) return;
  const afford::perception::PlaneSegmenter segmenter;
  const afford::perception::CurvedPrimitiveFinder finder;
  afford::perception::PlaneSegmentation planes;
  std::vector<afford::perception::CurvedPrimitive> curved;
  for (auto _ : state) {
    segmenter.segment(*cloud, planes);
    finder.find(*cloud, planes, curved);
    benchmark::DoNotOptimize(curved.data());
  }
  state.counters["planes"] = double(planes.planes.size());
  state.counters["curved"] = double(curved.size());
}
BENCHMARK(BM_PlanesAndCurvedMosd)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_TemporalFusion3Frames(benchmark::State& state) {
  const auto* cloud = mosd_frame(state, "learn0.pcd");
  if (cloud == nullptr) return;
  std::vector<float> depth(cloud->points.size());
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = cloud->points[i].z;
  const afford::perception::TemporalFusion fusion{afford::perception::DepthModel()};
  afford::perception::FusionResult out;
  for (auto _ : state) {
    fusion.fuse({&depth, &depth, &depth}, cloud->points.width, cloud->points.height, out);
    benchmark::DoNotOptimize(out.depth.data());
  }
}
BENCHMARK(BM_TemporalFusion3Frames)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
