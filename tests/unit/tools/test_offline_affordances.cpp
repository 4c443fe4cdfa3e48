// The offline view the visualizer draws with --png: a built-in scene through perception and the
// hierarchy in-process gives the scene's primitives and the labels asked for, in the world frame;
// a view that names neither or both of a scene and a file is refused by name.
#include <gtest/gtest.h>

#include <set>

#include "afford/common/error.hpp"
#include "afford/tools/offline_affordances.hpp"

TEST(OfflineAffordances, TheValveSceneGivesItsRingAndBimanualTurnsAroundIt) {
  afford::tools::OfflineView view;
  view.scene = "valve";
  const auto got = afford::tools::offline_affordances(view, {"Bi-Tn"}, 0.5);
  EXPECT_EQ(got.cloud.points.height, 480u);
  const afford::domain::Primitive* ring = nullptr;
  for (const auto& p : got.primitives) {
    if (p.type == afford::domain::Primitive::Type::Torus) ring = &p;
  }
  ASSERT_NE(ring, nullptr) << "no ring among " << got.primitives.size() << " primitives";
  ASSERT_FALSE(got.affordances.empty());
  const Eigen::Vector3d centre(ring->parameters[0], ring->parameters[1], ring->parameters[2]);
  for (const auto& a : got.affordances) {
    EXPECT_EQ(a.label, "Bi-Tn");
    EXPECT_GE(a.certainty, 0.5);
    ASSERT_TRUE(a.e2.has_value());
    // Both hands on the rim: within the major radius and the tube (and the hand's inset) of the centre.
    for (const auto* e : {&a.e1, &*a.e2}) {
      EXPECT_LT((e->translation() - centre).norm(), ring->parameters[6] + 0.05);
    }
  }
}

TEST(OfflineAffordances, AViewNeedsExactlyOneOfASceneAndACloudFile) {
  afford::tools::OfflineView view;
  EXPECT_THROW(afford::tools::offline_affordances(view, {}, 0.5), afford::InvalidInput);
  view.scene = "valve";
  view.cloud_file = "/nonexistent.pcd";
  EXPECT_THROW(afford::tools::offline_affordances(view, {}, 0.5), afford::InvalidInput);
  view.scene.clear();
  try {
    afford::tools::offline_affordances(view, {}, 0.5);
    FAIL() << "a missing cloud file was accepted";
  } catch (const afford::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent.pcd"), std::string::npos) << e.what();
  }
}
