// The demonstration learning nodes over DDS: the recorder writes the demonstrations it receives
// and counts and skips a malformed one; the learned-grasp node turns an object primitive into
// candidate grasps on /afford/learned_grasps (source LEARNED) near the object, skipping tables
// and bad primitives. And the segment geometry both rely on.
#include <gtest/gtest.h>

#include <cstdio>
#include <thread>

#include "afford/common/error.hpp"
#include "afford/dds/affordance_array.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/domain_messages.hpp"
#include "afford/demonstration_learning/demonstration_node.hpp"
#include "afford/demonstration_learning/segments.hpp"
#include "afford/demonstration_learning/synthetic.hpp"
#include "afford_msgs/msg/AffordanceArrayPubSubTypes.h"
#include "afford_msgs/msg/GraspDemonstrationPubSubTypes.h"
#include "afford_msgs/msg/PrimitiveArrayPubSubTypes.h"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace dl = afford::demonstration_learning;
using afford::geometry::Pose3;
using afford::test::eventually;
using Eigen::Vector3d;

namespace {

// A camera 1 m behind the object, looking along world x (optical: x right, y down, z forward).
Pose3 camera_at(const Vector3d& p) {
  Eigen::Matrix3d R;
  R << Vector3d(0, -1, 0), Vector3d(0, 0, -1), Vector3d(1, 0, 0);
  return Pose3(R, p);
}

std::vector<double> as_vector(const Pose3& X) {
  const auto& q = X.rotation();
  return {X.translation().x(), X.translation().y(), X.translation().z(), q.x(), q.y(), q.z(), q.w()};
}

}  // namespace

TEST(Segments, BlobOfAFaceOnBoxIsTheSyntheticWorldsBlob) {
  // A can 1 m in front of the camera: diag(w^2, h^2) / 12 (f / Z)^2 within the grid's 1 %.
  dl::ObjectSegment s;
  s.X_WP = Pose3(Eigen::Quaterniond::Identity(), Vector3d(1.0, 0, 0.8));
  s.extents = Vector3d(0.07, 0.07, 0.12);
  const Pose3 X_WC = camera_at(Vector3d(0, 0, 0.8));
  const Eigen::Matrix2d b = dl::segment_blob(s, X_WC, 580.0);
  std::mt19937_64 rng(1);
  const Eigen::Matrix2d expected = dl::blob_feature({"can", true, s.extents}, 580.0, 1.0, 0.0, rng);
  // The box's depth spreads its projection a little (1 +- 3.5 cm away): a few per cent.
  EXPECT_NEAR(b(0, 0), expected(0, 0), 0.03 * expected(0, 0));
  EXPECT_NEAR(b(1, 1), expected(1, 1), 0.03 * expected(1, 1));
  EXPECT_NEAR(b(0, 1), 0.0, 1e-6 * expected(0, 0));
  // The object frame: x from the camera to the object, z up.
  const Pose3 X_WO = dl::object_frame(s, X_WC);
  EXPECT_TRUE(X_WO.rotation().toRotationMatrix().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_THROW(dl::segment_blob(s, camera_at(Vector3d(2.0, 0, 0.8)), 580.0), afford::InvalidInput);  // behind
}

TEST(DemonstrationRecorder, WritesWhatArrivesAndSkipsMalformedDemonstrations) {
  const std::string path = ::testing::TempDir() + "/afford_recorded_demos.txt";
  std::remove(path.c_str());
  dl::DemonstrationRecorder recorder(path, afford::test::loopback_node(160));
  std::thread worker([&] { recorder.run(); });
  afford::dds::Participant peer(afford::test::loopback_participant(160));
  afford::dds::Writer<afford_msgs::msg::GraspDemonstrationPubSubType> writer(
      peer, "/afford/grasp_demonstrations", "command");
  ASSERT_TRUE(eventually([&] { return writer.matched_readers() > 0; }));
  for (int i = 0; i < 4; ++i) {
    afford_msgs::msg::GraspDemonstration m;
    m.object_id("mug");
    m.blob_moments({100.0 + i, 2.0, i == 2 ? 7.0 : 2.0, 300.0});  // the third is not symmetric
    m.object_centroid().x(0.5);
    m.hand_position().z(0.09 + i * 0.01);
    m.hand_orientation().w(1.0);
    writer.write(m);
  }
  ASSERT_TRUE(eventually([&] { return recorder.node().counter("demonstrations_recorded") == 3; }));
  EXPECT_EQ(recorder.node().counter("bad_inputs"), 1u);
  recorder.stop();
  worker.join();
  std::vector<dl::LineError> errors;
  const auto read = dl::read_demonstrations(path, errors);
  EXPECT_TRUE(errors.empty());
  ASSERT_EQ(read.size(), 3u);
  EXPECT_DOUBLE_EQ(read[2].blob(0, 0), 103.0);  // the fourth one, after the skipped third
  EXPECT_DOUBLE_EQ(read[2].hand_position.z(), 0.12);
}

TEST(LearnedGraspNode, ProposesGraspsForAnObjectPrimitive) {
  // A model of the synthetic world (short chain: the node test needs a model, not the best one).
  std::mt19937_64 rng(4);
  std::vector<dl::Demonstration> data;
  for (const auto& family : dl::default_families())
    for (int i = 0; i < 5; ++i) {
      const auto d =
          dl::demonstrate(dl::family_member(family, i, 0.08, rng), {}, 5, 0.008, 0.07, 580, 1.0, 0.05, rng);
      data.insert(data.end(), d.begin(), d.end());
    }
  dl::ModelParams mp;
  mp.burn_in = 30;
  mp.chains = 1;
  const std::string model_path = ::testing::TempDir() + "/afford_node_model.json";
  dl::Model::train(data, mp).save(model_path);

  dl::LearnedGraspParams p;
  p.model = model_path;
  const Pose3 X_WC = camera_at(Vector3d(-0.5, 0.0, 0.8));
  p.camera_pose = as_vector(X_WC);
  dl::LearnedGraspNode node(p, afford::test::loopback_node(161));
  std::thread worker([&] { node.run(); });
  afford::dds::Participant peer(afford::test::loopback_participant(161));
  afford::dds::Writer<afford_msgs::msg::PrimitiveArrayPubSubType> primitives(peer, "/afford/primitives",
                                                                             "state");
  afford::test::Inbox<afford_msgs::msg::AffordanceArray> inbox;
  afford::dds::Reader<afford_msgs::msg::AffordanceArrayPubSubType> grasps(peer, "/afford/learned_grasps",
                                                                          "state", inbox.callback());
  ASSERT_TRUE(eventually([&] { return primitives.matched_readers() > 0 && grasps.matched_writers() > 0; }));

  afford_msgs::msg::PrimitiveArray m;
  m.header().frame_id("world");
  m.header().stamp().sec(7);
  const auto add = [&](std::uint32_t id, const Vector3d& at, const Vector3d& extents, double area) {
    afford::domain::Primitive prim;  // an upright cylinder of the extents' radius
    prim.id = id;
    prim.type = afford::domain::Primitive::Type::Cylinder;
    prim.parameters = {at.x(), at.y(), at.z(), 0, 0, 1, extents.x() / 2};
    prim.pose = Pose3(Eigen::Quaterniond::Identity(), at);
    prim.extents = extents;
    prim.area = area;
    m.primitives().emplace_back();
    afford::dds::to_msg(prim, m.primitives().back());
  };
  const Vector3d can(0.5, 0.0, 0.81);
  add(3, can, Vector3d(0.07, 0.07, 0.12), 0.03);               // a can
  add(4, Vector3d(0.5, 0, 0.75), Vector3d(1.0, 0.7, 0), 0.7);  // the table: not an object
  add(5, can, Vector3d(0.07, 0.07, 0.12), 0.03);
  m.primitives().back().pose().position().x(std::nan(""));  // a broken primitive
  primitives.write(m);
  ASSERT_TRUE(inbox.at_least(1));
  const auto out = inbox.last();
  EXPECT_EQ(out.header().stamp().sec(), 7);
  ASSERT_EQ(out.affordances().size(), 6u);  // the can's 6 candidates only
  EXPECT_EQ(out.embodiment(), "learned");
  EXPECT_EQ(out.poses().size(), 6u);
  const afford::dds::AffordancePoses poses(out);
  for (const auto& a : out.affordances()) {
    EXPECT_EQ(a.source(), afford_msgs::msg::Affordance_Constants::SOURCE_LEARNED);
    EXPECT_EQ(a.label(), "G");
    ASSERT_EQ(a.primitive_ids().size(), 1u);
    EXPECT_EQ(a.primitive_ids()[0], 3u);
    EXPECT_GE(a.certainty(), 0.0);
    EXPECT_LE(a.certainty(), 1.0);
    ASSERT_EQ(poses.of(a).size(), 1u);
    const Pose3 X_WE = poses.of(a)[0];
    EXPECT_LT((X_WE.translation() - can).norm(), 0.25);  // grasps of a can, not of the table
  }
  EXPECT_EQ(node.node().counter("bad_inputs"), 1u);
  EXPECT_EQ(node.node().counter("objects"), 1u);
  node.stop();
  worker.join();

  // No model, or a broken model file: refused at start.
  p.model = ::testing::TempDir() + "/missing_model.json";
  EXPECT_THROW(dl::LearnedGraspNode(p, afford::test::loopback_node(162)), afford::InvalidInput);
}
