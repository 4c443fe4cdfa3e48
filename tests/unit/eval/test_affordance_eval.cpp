// The hierarchy on real frames, through afford_eval affordances' scoring: on mOSD's box-only
// frames the prismatic grasps lie on the boxes (their edges and rims: G-Pr needs a free edge
// within the hand's span) or on the table's rim, never inside the table top and hardly ever in
// space the camera saw through (a surface fitted where there is none).
#include <gtest/gtest.h>

#include <filesystem>

#include "affordance_eval.hpp"
#include "perception_eval.hpp"
#include "test_support.hpp"

namespace ev = afford::eval;

TEST(AffordanceEval, PrismaticGraspsOnRealBoxFramesLieOnTheBoxesOrTheTablesRim) {
  AFFORD_REQUIRE_DATA("mosd/learn");
  const std::string categories_file =
      std::string(AFFORD_SOURCE_DIR) + "/tools/eval/data/mosd_learn_categories.txt";
  const auto categories = ev::read_categories(categories_file);
  std::vector<std::string> files;
  for (const auto& [name, category] : categories) {
    if (ev::category_shape(category) == ev::ObjectShape::Box)
      files.push_back((data_path / (name + ".pcd")).string());
  }
  ASSERT_GE(files.size(), 20u) << "the learn split's box-only frames";
  ev::AffordanceEvalOptions options;
  options.categories_file = categories_file;
  const ev::MosdAffordanceScores s = ev::score_affordances_mosd(files, options);
  EXPECT_EQ(s.frames, files.size());
  EXPECT_EQ(s.box_frames, files.size());
  const ev::PrismaticTally& t = s.prismatic_box_frames;
  ASSERT_GT(t.poses, 1000u);
  // Every frame has a table to stand things on, and almost every box has a grasp.
  EXPECT_EQ(s.support_on_table, s.frames);
  EXPECT_GE(double(s.grasped_objects), 0.9 * double(s.graspable_objects));
  // No G-Pr in the table top's middle: a plane's middle is no edge.
  EXPECT_EQ(t.inside_table, 0u);
  EXPECT_EQ(s.frames_with_grasp_inside_table, 0u);
  // 19 of 20 on the boxes or the table's rim; at most 1 in 30 where the camera saw through.
  EXPECT_GE(double(t.on_objects + t.on_table_rim), 0.95 * double(t.poses));
  EXPECT_LE(double(t.in_free_space), double(t.poses) / 30.0);
}
