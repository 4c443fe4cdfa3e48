// Perception's own stages allocate nothing per frame once their buffers have grown: the whole
// pipeline on a frame it has seen before, with malloc counted per stage (this executable replaces
// malloc, calloc and realloc with counting wrappers around glibc's own; operator new goes through
// malloc). The plane segmentation, the surface geometry, the patches and the final transform
// allocate nothing. The cylinder and sphere fits (PCL's RANSAC) and the plane boundaries
// (OpenCV's contours) still do; their counts are recorded as test properties.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <map>
#include <string>

#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "test_support.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

using namespace afford::perception;

namespace {

// Allocations per stage of one process() call.
struct StageCounts {
  std::map<std::string, long> per_stage;
  long last = 0;
  static void observe(const char* stage, void* context) {
    auto* self = static_cast<StageCounts*>(context);
    const long now = g_allocations.load();
    self->per_stage[stage] += now - self->last;
    self->last = g_allocations.load();  // the map's own node, if any, is not the stage's
  }
  std::string describe() const {
    std::string s;
    for (const auto& [stage, n] : per_stage) s += " " + stage + "=" + std::to_string(n);
    return s;
  }
};

StageCounts steady_state_allocations(PerceptionPipeline& pipeline, const afford::cloud::Cloud& cloud,
                                     const afford::geometry::Pose3& X_WC) {
  PerceptionFrame frame;
  for (int warm = 0; warm < 2; ++warm) pipeline.process(cloud, std::nullopt, X_WC, frame);
  EXPECT_TRUE(frame.rejected.empty()) << frame.rejected;
  EXPECT_FALSE(frame.primitives.empty());
  StageCounts counts;
  // Every stage name exists before the counted frame, so the map allocates nothing during it.
  for (const char* stage : {"planes", "surface", "curved", "describe", "patches", "finalize"})
    counts.per_stage[stage] = 0;
  pipeline.set_stage_observer(&StageCounts::observe, &counts);
  const long before = g_allocations.load();
  counts.last = before;
  pipeline.process(cloud, std::nullopt, X_WC, frame);
  pipeline.set_stage_observer(nullptr, nullptr);
  return counts;
}

void expect_own_stages_allocate_nothing(const StageCounts& counts) {
  for (const char* stage : {"planes", "surface", "patches", "finalize"}) {
    EXPECT_EQ(counts.per_stage.at(stage), 0)
        << stage << " allocated; allocations per stage:" << counts.describe();
  }
  for (const char* stage : {"curved", "describe"}) {
    ::testing::Test::RecordProperty(std::string("allocations_") + stage,
                                    std::to_string(counts.per_stage.at(stage)));
  }
}

}  // namespace

TEST(PerceptionAllocations, TheCounterSeesAllocations) {
  const long before = g_allocations.load();
  std::string* s = new std::string(100, 'x');
  void* p = std::malloc(64);
  EXPECT_GE(g_allocations.load() - before, 2);
  std::free(p);
  delete s;
}

TEST(PerceptionAllocations, OwnStagesAllocateNothingOnASyntheticFrameSeenAgain) {
  afford::scene_source::SceneSourceParams params;
  params.scene = "valve";
  afford::scene_source::FrameSource source(params);
  const auto cloud = afford::cloud::decode(source.frame(0).cloud);
  PerceptionParams perception;
  perception.up = {0, 0, 1};
  PerceptionPipeline pipeline(perception);
  expect_own_stages_allocate_nothing(steady_state_allocations(pipeline, cloud, source.X_WC()));
}

TEST(PerceptionAllocations, OwnStagesAllocateNothingOnARealFrameSeenAgain) {
  AFFORD_REQUIRE_DATA("mosd/learn/learn0.pcd");
  const auto cloud = afford::cloud::decode(afford::scene_source::read_cloud_file(data_path.string()));
  PerceptionPipeline pipeline;
  expect_own_stages_allocate_nothing(steady_state_allocations(pipeline, cloud, afford::geometry::Pose3()));
}
