// afford_eval perception's bookkeeping: categories come from a sidecar file, not from frame
// numbers; frames that cannot be scored are counted with their reason, never scored as empty
// frames; the cylinder figures count what is reported on frames of known shapes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "afford/common/error.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"
#include "perception_eval.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
namespace ev = afford::eval;

namespace {

class PerceptionEval : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afford_perception_eval_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }
  fs::path dir_;
};

// The synthetic table scene's first frame: organized, with a per-pixel 'label' field.
afford::cloud::CloudMessage table_frame() {
  afford::scene_source::SceneSourceParams params;
  params.scene = "table";
  afford::scene_source::FrameSource source(params);
  return source.frame(0).cloud;
}

}  // namespace

TEST_F(PerceptionEval, CategoriesComeFromTheSidecarFile) {
  const auto categories =
      ev::read_categories(write("c.txt", "# comment\n\nframe_a boxes\nframe_b  cylindrical  # note\n"));
  ASSERT_EQ(categories.size(), 2u);
  EXPECT_EQ(categories.at("frame_a"), "boxes");
  EXPECT_EQ(categories.at("frame_b"), "cylindrical");
  EXPECT_EQ(ev::category_shape("boxes"), ev::ObjectShape::Box);
  EXPECT_EQ(ev::category_shape("stacked"), ev::ObjectShape::Box);
  EXPECT_EQ(ev::category_shape("cylindrical"), ev::ObjectShape::Cylinder);
  EXPECT_EQ(ev::category_shape("occluded"), ev::ObjectShape::Unknown);
  // Errors name the file and line.
  try {
    ev::read_categories(write("bad.txt", "frame_a boxes\nframe_b\n"));
    FAIL() << "a line without a category was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:2"), std::string::npos) << e.what();
  }
  try {
    ev::read_categories(write("twice.txt", "frame_a boxes\nframe_a stacked\n"));
    FAIL() << "a frame listed twice was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("twice.txt:2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ev::read_categories(path("missing.txt")), afford::InvalidInput);
  // The shipped file of the mOSD learn split lists its 45 frames.
  const auto learn =
      ev::read_categories(std::string(AFFORD_SOURCE_DIR) + "/tools/eval/data/mosd_learn_categories.txt");
  EXPECT_EQ(learn.size(), 45u);
  EXPECT_EQ(learn.at("learn0"), "boxes");
  EXPECT_EQ(learn.at("learn44"), "cylindrical");
}

TEST_F(PerceptionEval, FramesThatCannotBeScoredAreCountedWithTheirReason) {
  const afford::cloud::CloudMessage organized = table_frame();
  afford::scene_source::write_pcd_file(organized, afford::geometry::Pose3(), path("good.pcd"));
  // The same points as one row: organized again (labels with their points) and scored.
  afford::cloud::CloudMessage row = organized;
  row.width = organized.width * organized.height;
  row.height = 1;
  row.row_step = row.width * row.point_step;
  afford::scene_source::write_pcd_file(row, afford::geometry::Pose3(), path("row.pcd"));
  write("broken.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y\n");
  const std::string categories = write("categories.txt", "good boxes\nrow boxes\n");
  ev::PerceptionEvalOptions options;
  options.categories_file = categories;
  const auto out =
      ev::evaluate_perception_files({path("good.pcd"), path("row.pcd"), path("broken.pcd")}, options);
  EXPECT_EQ(out["frames"], 2u);
  ASSERT_EQ(out["frames_rejected"], 1u);
  const std::string broken_reason = out["rejected"][0]["reason"];
  EXPECT_EQ(out["rejected"][0]["file"], path("broken.pcd"));
  EXPECT_FALSE(broken_reason.empty());
  // Organized from one row, the frame scores as its organized original (the table found).
  EXPECT_EQ(out["table_found"], 1.0);
  // The scored frames are box-only frames by their category: every cylinder or sphere of 200 px
  // or more on them counts as spurious, and the precision figures are over them alone.
  EXPECT_EQ(out["box_only_frames"], 2u);
  EXPECT_EQ(out["frames_uncategorised"], 0u);
  const double spurious = out["spurious_cylinders_per_frame"];
  EXPECT_EQ(2.0 * spurious, static_cast<double>(out["cylinders_reported"].get<std::size_t>()));
  if (out["cylinders_reported"].get<std::size_t>() > 0) {
    EXPECT_EQ(out["cylinder_precision"], 0.0);
  }
  // Without a categories file the frame still counts, but in no shape figure.
  const auto uncategorised = ev::evaluate_perception_files({path("good.pcd")}, {});
  EXPECT_EQ(uncategorised["frames"], 1u);
  EXPECT_EQ(uncategorised["frames_uncategorised"], 1u);
  EXPECT_EQ(uncategorised["box_only_frames"], 0u);
  EXPECT_TRUE(uncategorised["spurious_cylinders_per_frame"].is_null());
  EXPECT_TRUE(uncategorised["cylinder_precision"].is_null());
}

TEST_F(PerceptionEval, ShuffledRealFramesAreOrganizedAgainAndScored) {
  // Real frames as another tool writes them: invalid points dropped, the rest in any order.
  // Perception must find the same table and objects.
  AFFORD_REQUIRE_DATA("mosd/learn");
  std::vector<std::string> files;
  for (const char* name : {"learn0.pcd", "learn27.pcd", "learn44.pcd"})
    files.push_back((data_path / name).string());
  // The shuffle itself: every finite point once, labels with their points, order changed.
  const auto organized = afford::cloud::decode(afford::scene_source::read_cloud_file(files[0]));
  const auto shuffled = ev::unorganized(organized, 7);
  EXPECT_EQ(shuffled.points.height, 1u);
  EXPECT_EQ(shuffled.points.size(), organized.finite_count());
  ASSERT_EQ(shuffled.extras.size(), organized.extras.size());
  double label_sum_in = 0, label_sum_out = 0;
  for (std::size_t i = 0; i < organized.points.size(); ++i) {
    if (std::isfinite(organized.points[i].z)) label_sum_in += organized.extras[0].values[i];
  }
  for (double v : shuffled.extras[0].values) label_sum_out += v;
  EXPECT_EQ(label_sum_in, label_sum_out);
  // Scored: the three frames (boxes, occluded, cylinders; 7 objects) organized again from the
  // shuffle, against the frames as recorded. Organizing again loses the points the new image's
  // z-buffer hides and leaves holes, so an object near 80 % may drop below it: one of 7 (0.15)
  // is allowed, no more; the table must be found in each frame.
  ev::PerceptionEvalOptions options;
  options.categories_file = std::string(AFFORD_SOURCE_DIR) + "/tools/eval/data/mosd_learn_categories.txt";
  const auto recorded = ev::evaluate_perception_files(files, options);
  options.unorganize_seed = 1;
  const auto out = ev::evaluate_perception_files(files, options);
  EXPECT_EQ(out["frames"], 3u);
  EXPECT_EQ(out["frames_rejected"], 0u);
  EXPECT_EQ(out["table_found"], 1.0);
  EXPECT_GE(out["mean_purity"].get<double>(), 0.98);
  EXPECT_GE(out["objects_covered_80"].get<double>(), recorded["objects_covered_80"].get<double>() - 0.15);
}
