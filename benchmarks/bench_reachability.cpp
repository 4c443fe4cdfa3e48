// Reachability: stability-map generation in configurations per second (1 and 2 threads), the
// latency of one S_e(x, R) query and of eq. 11's projection, and scoring 1000 hypotheses with
// both hands (eqs. 12-14). The targets: a query <= 1 us median, 1000 hypotheses <= 1 ms.
//   build/bin/bench_reachability --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>

#include "afford/reachability/map_builder.hpp"
#include "afford/reachability/reachable.hpp"

namespace {

namespace ra = afford::reachability;
using afford::geometry::Pose3;
using Eigen::Vector3d;

std::shared_ptr<const afford::robot::RobotModel> humanoid() {
  static auto model =
      afford::robot::RobotModel::from_urdf_file(AFFORD_SOURCE_DIR "/robots/afford_humanoid.urdf");
  return model;
}

ra::MapBuildParams hand(const std::string& name, std::uint64_t samples) {
  ra::MapBuildParams p;
  p.end_effector = name;
  p.tip_link = name == "left_hand" ? "l_hand_tcp" : "r_hand_tcp";
  p.samples = samples;
  return p;
}

// Maps at the paper's resolution (6 cm, 0.75 rad) with 400k draws each (~120k valid).
std::shared_ptr<const ra::StabilityMap> map_of(const std::string& name) {
  static std::map<std::string, std::shared_ptr<const ra::StabilityMap>> maps;
  if (!maps.count(name))
    maps[name] = std::make_shared<ra::StabilityMap>(ra::MapBuilder(humanoid(), hand(name, 400000)).build());
  return maps[name];
}

void BM_MapGeneration(benchmark::State& state) {
  auto p = hand("left_hand", 65536);
  p.threads = static_cast<int>(state.range(0));
  const ra::MapBuilder builder(humanoid(), p);
  const ra::MapHeader header = map_of("left_hand")->header();
  std::uint64_t samples = 0, valid = 0;
  for (auto _ : state) {
    ra::MapHeader fresh = header;
    fresh.samples = fresh.valid_samples = 0;
    ra::StabilityMap map(fresh);
    const auto done = builder.extend(map, 65536);
    samples += done.samples;
    valid += done.valid;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  state.counters["valid_per_s"] = benchmark::Counter(static_cast<double>(valid), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MapGeneration)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// A uniformly random rotation from the seeded stream (Eigen's UnitRandom uses std::rand).
Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

// Poses spread over the map's bounds: most in the reached workspace, some outside it.
std::vector<Pose3> poses(const ra::StabilityMap& map, std::size_t n) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose3> out;
  const Vector3d lo = map.header().min, hi = map.header().max();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d p = lo + (hi - lo).cwiseProduct(Vector3d(u(rng), u(rng), u(rng)));
    out.emplace_back(random_rotation(rng), p);
  }
  return out;
}

void BM_Query(benchmark::State& state) {
  const auto map = map_of("left_hand");
  const auto queries = poses(*map, 4096);
  std::vector<Eigen::Matrix3d> R;
  for (const auto& q : queries) R.push_back(q.rotation().toRotationMatrix());
  std::size_t i = 0;
  double sum = 0.0;
  for (auto _ : state) {
    sum += map->stability(queries[i].translation(), R[i]);
    i = (i + 1) % queries.size();
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Query)->Unit(benchmark::kNanosecond);

void BM_ProjectedEq11(benchmark::State& state) {
  const auto map = map_of("left_hand");
  const auto queries = poses(*map, 4096);
  std::size_t i = 0;
  double sum = 0.0;
  for (auto _ : state) {
    sum += map->projected(queries[i].translation());
    i = (i + 1) % queries.size();
  }
  benchmark::DoNotOptimize(sum);
}
BENCHMARK(BM_ProjectedEq11)->Unit(benchmark::kNanosecond);

// 1000 hypotheses in a 2 x 2 x 1.6 m box in front of the robot: grasps, supports and 10 %
// bimanual turns, scored with both hands' maps.
void BM_Filter(benchmark::State& state) {
  const ra::ReachabilityScorer scorer(
      {{"left_hand", map_of("left_hand"), {"*"}}, {"right_hand", map_of("right_hand"), {"*"}}}, {});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<ra::Candidate> candidates;
  const char* labels[] = {"G-Pr", "Sp", "Hd", "Ln"};
  for (std::int64_t i = 0; i < state.range(0); ++i) {
    ra::Candidate c;
    c.id = static_cast<std::uint64_t>(i);
    c.primitive = static_cast<std::uint32_t>(i % 40);
    const auto pose = [&] {
      return Pose3(random_rotation(rng),
                   Vector3d(2.0 * u(rng) - 0.5, 2.0 * u(rng) - 1.0, 0.2 + 1.6 * u(rng)));
    };
    if (i % 10 == 0) {
      c.label = "Bi-Tn";
      c.end_effector_poses = {pose(), pose()};
    } else {
      c.label = labels[i % 4];
      c.end_effector_poses = {pose()};
    }
    candidates.push_back(c);
  }
  const Pose3 X_WB;
  std::size_t reachable = 0;
  for (auto _ : state) {
    const auto scored = scorer.score(candidates, X_WB);
    reachable = 0;
    for (const auto& s : scored) reachable += s.reachable;
  }
  state.counters["reachable"] = static_cast<double>(reachable);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Filter)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
