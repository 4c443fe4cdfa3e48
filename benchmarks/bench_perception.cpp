// Perception on real 640x480 frames (mOSD learn, ../shared/data or $AFFORD_DATA_DIR), one thread:
// each stage, the whole frame (planes, cylinders, spheres, descriptions, surface geometry,
// patches), the occupancy update, and PCL's OrganizedMultiPlaneSegmentation and RegionGrowing +
// SAC on the same frames as baselines. Run: build/bin/bench_perception
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>

#include "afford/perception/pipeline.hpp"
#include "afford/perception/temporal_fusion.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "pcl_baselines.hpp"
#include "test_support.hpp"

namespace {

using namespace afford::perception;

const char* kFrames[] = {"learn0.pcd", "learn20.pcd", "learn40.pcd"};

const afford::cloud::Cloud* mosd_frame(benchmark::State& state) {
  static std::map<std::string, afford::cloud::Cloud> cache;
  const std::string name = kFrames[state.range(0)];
  if (!cache.count(name)) {
    const auto file = afford::test::data_dir() / "mosd" / "learn" / name;
    if (!std::filesystem::exists(file)) {
      state.SkipWithError(("no real data at " + file.string()).c_str());
      return nullptr;
    }
    cache[name] = afford::cloud::decode(afford::scene_source::read_cloud_file(file.string()));
  }
  state.SetLabel(name);
  return &cache[name];
}

void BM_Planes(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  const PlaneSegmenter segmenter;
  PlaneSegmentation out;
  for (auto _ : state) {
    segmenter.segment(*cloud, out);
    benchmark::DoNotOptimize(out.planes.data());
  }
  state.counters["planes"] = double(out.planes.size());
}
BENCHMARK(BM_Planes)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_CylindersAndSpheres(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  const PlaneSegmenter segmenter;
  const CurvedPrimitiveFinder finder;
  PlaneSegmentation planes, fresh;
  std::vector<CurvedPrimitive> curved;
  segmenter.segment(*cloud, fresh);
  // The surface samples the pipeline gives it (off the planes that cannot hold a cylinder).
  std::vector<std::uint8_t> mask(cloud->points.size(), 0);
  std::vector<bool> narrow;
  finder.narrow_planes(*cloud, fresh, narrow);
  for (std::size_t r = 0; r < fresh.planes.size(); ++r) {
    if (!narrow[r]) {
      for (auto i : fresh.planes[r].pixels) mask[i] = 1;
    }
  }
  SurfaceGeometry surface;
  SurfaceEstimator().estimate(*cloud, surface, &mask);
  for (auto _ : state) {
    state.PauseTiming();
    planes = fresh;  // find() edits the planes
    state.ResumeTiming();
    finder.find(*cloud, planes, curved, &surface);
    benchmark::DoNotOptimize(curved.data());
  }
  state.counters["curved"] = double(curved.size());
}
BENCHMARK(BM_CylindersAndSpheres)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_SurfaceGeometry(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  const SurfaceEstimator estimator;
  SurfaceGeometry out;
  for (auto _ : state) {
    estimator.estimate(*cloud, out);
    benchmark::DoNotOptimize(out.points.data());
  }
}
BENCHMARK(BM_SurfaceGeometry)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The whole frame as the node runs it (occupancy excluded: it has its own thread), and the
// stage times of the last run as counters.
void whole_frame(benchmark::State& state, const afford::cloud::Cloud& cloud,
                 const afford::geometry::Pose3& X_WC, const PerceptionParams& params) {
  PerceptionPipeline pipeline(params);
  PerceptionFrame frame;
  StageTimes sum;
  for (auto _ : state) {
    pipeline.process(cloud, std::nullopt, X_WC, frame);
    benchmark::DoNotOptimize(frame.primitives.data());
    sum.planes += frame.times.planes, sum.curved += frame.times.curved, sum.describe += frame.times.describe;
    sum.surface += frame.times.surface, sum.patches += frame.times.patches;
  }
  const double n = double(state.iterations());
  state.counters["primitives"] = double(frame.primitives.size());
  state.counters["patches"] = double(frame.patches.size());
  state.counters["ms_planes"] = sum.planes / n;
  state.counters["ms_curved"] = sum.curved / n;
  state.counters["ms_describe"] = sum.describe / n;
  state.counters["ms_surface"] = sum.surface / n;
  state.counters["ms_patches"] = sum.patches / n;
}

void BM_WholeFrame(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud != nullptr) whole_frame(state, *cloud, afford::geometry::Pose3(), PerceptionParams{});
}
BENCHMARK(BM_WholeFrame)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The whole frame on the synthetic scenes the pipeline and its soak run (640x480, sensor noise,
// up known), in the world frame.
const char* kScenes[] = {"valve", "table", "staircase"};
void BM_WholeFrameSynthetic(benchmark::State& state) {
  afford::scene_source::SceneSourceParams source_params;
  source_params.scene = kScenes[state.range(0)];
  afford::scene_source::FrameSource source(source_params);
  const auto cloud = afford::cloud::decode(source.frame(0).cloud);
  PerceptionParams params;
  params.up = {0, 0, 1};
  state.SetLabel(kScenes[state.range(0)]);
  whole_frame(state, cloud, source.X_WC(), params);
}
BENCHMARK(BM_WholeFrameSynthetic)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_OccupancyUpdate(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  OccupancyMap map;
  for (auto _ : state) {
    map.insert(*cloud, afford::geometry::Pose3());
  }
  state.counters["occupied_leaves"] = double(map.occupied_leaves());
}
BENCHMARK(BM_OccupancyUpdate)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_TemporalFusion3Frames(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  std::vector<float> depth(cloud->points.size());
  for (std::size_t i = 0; i < depth.size(); ++i) depth[i] = cloud->points[i].z;
  const TemporalFusion fusion{DepthModel()};
  FusionResult out;
  for (auto _ : state) {
    fusion.fuse({&depth, &depth, &depth}, cloud->points.width, cloud->points.height, out);
    benchmark::DoNotOptimize(out.depth.data());
  }
}
BENCHMARK(BM_TemporalFusion3Frames)->Arg(0)->Unit(benchmark::kMillisecond);

// ---- PCL baselines on the same frames ----

void BM_PclOrganizedMultiPlane(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  afford::bench::BaselineResult r;
  for (auto _ : state) {
    r = afford::bench::pcl_organized_multi_plane(*cloud);
    benchmark::DoNotOptimize(r);
  }
  state.counters["planes"] = double(r.planes);
}
BENCHMARK(BM_PclOrganizedMultiPlane)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_PclRegionGrowingSac(benchmark::State& state) {
  const auto* cloud = mosd_frame(state);
  if (cloud == nullptr) return;
  afford::bench::BaselineResult r;
  for (auto _ : state) {
    r = afford::bench::pcl_region_growing_sac(*cloud);
    benchmark::DoNotOptimize(r);
  }
  state.counters["segments"] = double(r.segments);
  state.counters["planes"] = double(r.planes);
  state.counters["cylinders"] = double(r.cylinders);
}
BENCHMARK(BM_PclRegionGrowingSac)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
