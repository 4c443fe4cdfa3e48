// Micro-benchmarks of the per-frame foundation work: PointCloud2 decode/encode of a 640x480
// cloud, the synthetic renderer and the sensor model, and reading a real mOSD PCD (when the
// shared data is present) with our PCD reader and, for reference, with PCL's.
// Run: build/bin/bench_foundation
#include <benchmark/benchmark.h>
#include <pcl/io/pcd_io.h>

#include <cstdlib>
#include <filesystem>

#include "afford/common/point_cloud.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/synthetic.hpp"
#include "test_support.hpp"

using namespace afford;

namespace {

const scene_source::RayHits& table_hits() {
  static const scene_source::RayHits hits = [] {
    const auto scene = scene_source::make_scene("table");
    return scene_source::render_exact(scene, geometry::look_at(scene.camera_position, scene.camera_target),
                                      scene_source::SensorModel{});
  }();
  return hits;
}

void BM_DecodePointCloud2_640x480(benchmark::State& state) {
  const cloud::CloudMessage message =
      scene_source::simulate_sensor(table_hits(), scene_source::SensorModel{}, 1, 0);
  cloud::Cloud out;  // reused across iterations, as a node reuses it across frames
  for (auto _ : state) {
    cloud::decode(message, out);
    benchmark::DoNotOptimize(out.points.points.data());
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(message.data.size()));
}
BENCHMARK(BM_DecodePointCloud2_640x480)->Unit(benchmark::kMillisecond);

void BM_EncodePointCloud2_640x480(benchmark::State& state) {
  const cloud::Cloud cloud =
      cloud::decode(scene_source::simulate_sensor(table_hits(), scene_source::SensorModel{}, 1, 0));
  cloud::CloudMessage out;
  for (auto _ : state) {
    cloud::encode(cloud, out);
    benchmark::DoNotOptimize(out.data.data());
  }
}
BENCHMARK(BM_EncodePointCloud2_640x480)->Unit(benchmark::kMillisecond);

void BM_RenderExactTable(benchmark::State& state) {
  const auto scene = scene_source::make_scene("table");
  const auto X_WC = geometry::look_at(scene.camera_position, scene.camera_target);
  for (auto _ : state)
    benchmark::DoNotOptimize(scene_source::render_exact(scene, X_WC, scene_source::SensorModel{}));
}
BENCHMARK(BM_RenderExactTable)->Unit(benchmark::kMillisecond);

void BM_SimulateStructuredLightSensor(benchmark::State& state) {
  std::uint64_t frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        scene_source::simulate_sensor(table_hits(), scene_source::SensorModel{}, 1, frame++));
  }
}
BENCHMARK(BM_SimulateStructuredLightSensor)->Unit(benchmark::kMillisecond);

// A 640x480 binary_compressed mOSD frame (label x y z rgba), or empty when the data is absent.
std::string mosd_frame(benchmark::State& state) {
  const auto file = afford::test::data_dir() / "mosd" / "learn" / "learn0.pcd";
  if (std::filesystem::exists(file)) return file.string();
  state.SkipWithError(("no real data at " + file.string()).c_str());
  return "";
}

void BM_ReadMosdPcd(benchmark::State& state) {
  const std::string file = mosd_frame(state);
  if (file.empty()) return;
  for (auto _ : state) benchmark::DoNotOptimize(scene_source::read_cloud_file(file));
}
BENCHMARK(BM_ReadMosdPcd)->Unit(benchmark::kMillisecond);

// The same file through PCL 1.13's PCDReader, which read_cloud_file no longer uses.
void BM_ReadMosdPcdWithPcl(benchmark::State& state) {
  const std::string file = mosd_frame(state);
  if (file.empty()) return;
  for (auto _ : state) {
    pcl::PCLPointCloud2 cloud;
    benchmark::DoNotOptimize(pcl::io::loadPCDFile(file, cloud));
  }
}
BENCHMARK(BM_ReadMosdPcdWithPcl)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
