// /tf over DDS: afford_robot_state publishes the URDF's tree from /joint_states as
// robot_state_publisher does, and a TfListener on another participant composes it back into the
// forward kinematics of the robot model; a bad joint state or transform is refused with its
// reason and the node goes on.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "afford/dds/tf_listener.hpp"
#include "afford/robot/robot_model.hpp"
#include "afford/robot_state/robot_state_node.hpp"
#include "dds_test_support.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "test_support.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

using afford::test::eventually;
using namespace std::chrono_literals;

namespace {

constexpr int kDomain = 214;

sensor_msgs::msg::JointState joint_state(const std::vector<std::string>& names,
                                         const std::vector<double>& positions, std::int32_t sec) {
  sensor_msgs::msg::JointState m;
  m.header().stamp().sec(sec);
  m.name(names);
  m.position(positions);
  return m;
}

afford::geometry::Pose3 pose(const Eigen::Isometry3d& X) {
  return afford::geometry::Pose3(Eigen::Matrix3d(X.linear()), X.translation());
}

}  // namespace

TEST(RobotState, PublishesTheUrdfTreeThatComposesToTheModelsKinematics) {
  const auto model = afford::robot::RobotModel::from_urdf_file(afford::robot::default_robot_path());
  afford::robot_state::RobotStateParams params;
  afford::robot_state::RobotStateNode node(params, afford::test::loopback_node(kDomain));
  std::thread worker([&] { node.run(); });
  struct Join {
    afford::robot_state::RobotStateNode& node;
    std::thread& worker;
    ~Join() {
      node.stop();
      worker.join();
    }
  } join{node, worker};

  afford::dds::Node peer("peer", afford::test::loopback_node(kDomain));
  afford::dds::TfListener tf(peer, {});
  afford::dds::Writer<sensor_msgs::msg::JointStatePubSubType> joints(peer.participant(), "/joint_states",
                                                                     "sensor_stream");
  ASSERT_TRUE(eventually([&] { return joints.matched_readers() > 0; }, 60s))
      << "waited for the node's /joint_states";
  // The fixed joints arrive at once (transient local): the camera on the head.
  ASSERT_TRUE(eventually([&] { return tf.buffer().has_frame("camera_link"); }, 60s))
      << "waited for /tf_static";

  // The left arm and torso in one message, the right arm in another (merged by name).
  Eigen::VectorXd q = model->neutral_configuration();
  const std::vector<std::string> left{"torso_yaw",        "torso_pitch",     "neck_yaw",       "neck_pitch",
                                      "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                                      "l_wrist_yaw",      "l_wrist_pitch",   "l_wrist_roll"};
  const std::vector<std::string> right{"r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
                                       "r_wrist_yaw",      "r_wrist_pitch",   "r_wrist_roll"};
  std::vector<double> left_q, right_q;
  for (const auto& n : left) {
    const int j = model->joint_index(n);
    q(j) = 0.5 * (model->joints()[j].lower + model->joints()[j].upper) + 0.1;
    left_q.push_back(q(j));
  }
  for (const auto& n : right) {
    const int j = model->joint_index(n);
    q(j) = 0.3 * model->joints()[j].lower + 0.7 * model->joints()[j].upper;
    right_q.push_back(q(j));
  }
  constexpr std::int64_t kStamp = 1000LL * 1000000000LL;
  ASSERT_TRUE(eventually(
      [&] {
        auto l = joint_state(left, left_q, 1000), r = joint_state(right, right_q, 1000);
        joints.write(l);
        joints.write(r);
        std::this_thread::sleep_for(50ms);
        return tf.buffer().lookup("pelvis", "l_hand_tcp", kStamp) &&
               tf.buffer().lookup("pelvis", "r_hand_tcp", kStamp);
      },
      60s))
      << "waited for /tf of both arms: " << tf.buffer().lookup("pelvis", "l_hand_tcp", kStamp).error;

  afford::robot::LinkPoses X_RL;
  model->forward_kinematics(q, X_RL);
  for (const char* link : {"l_hand_tcp", "r_hand_tcp", "camera_link"}) {
    const auto got = tf.buffer().lookup("pelvis", link, kStamp);
    ASSERT_TRUE(got) << link << ": " << got.error;
    const auto want = pose(X_RL[model->link_index("pelvis")].inverse() * X_RL[model->link_index(link)]);
    EXPECT_TRUE(got.transform.is_approx(want, 1e-9)) << link;
  }
  // Joints without a position have no /tf: the legs were never given.
  const auto legs = tf.buffer().lookup("pelvis", "l_sole", kStamp);
  EXPECT_FALSE(legs);
  EXPECT_NE(legs.error.find("l_"), std::string::npos) << legs.error;

  // A joint state with a NaN is refused whole and counted; the next one is published.
  const auto bad_before = node.node().counter("bad_inputs");
  auto nan = joint_state({"l_elbow"}, {std::nan("")}, 1001);
  joints.write(nan);
  ASSERT_TRUE(eventually([&] { return node.node().counter("bad_inputs") > bad_before; }, 60s))
      << "waited for the NaN joint state to be refused";
  ASSERT_TRUE(eventually(
      [&] {
        auto again = joint_state(left, left_q, 1002);
        joints.write(again);
        std::this_thread::sleep_for(50ms);
        return tf.buffer().lookup("pelvis", "l_hand_tcp", 1002LL * 1000000000LL).ok;
      },
      60s))
      << "waited for /tf after the refused joint state";
}

TEST(TfListener, RefusesBadTransformsOneByOneAndKeepsTheRest) {
  afford::dds::Node listener("listener", afford::test::loopback_node(kDomain + 1));
  afford::dds::TfListener tf(listener, {});
  afford::dds::Participant peer(afford::test::loopback_participant(kDomain + 1));
  afford::dds::Writer<tf2_msgs::msg::TFMessagePubSubType> writer(peer, "/tf", "tf");
  ASSERT_TRUE(eventually([&] { return writer.matched_readers() > 0; }, 60s))
      << "waited for the listener's /tf";
  tf2_msgs::msg::TFMessage m;
  const auto add = [&](const std::string& parent, const std::string& child, double x, double qw) {
    m.transforms().emplace_back();
    auto& t = m.transforms().back();
    t.header().stamp().sec(7);
    t.header().frame_id(parent);
    t.child_frame_id(child);
    t.transform().translation().x(x);
    t.transform().rotation().w(qw);
  };
  add("odom", "base_footprint", 1.0, 1.0);
  add("odom", "nan_link", std::nan(""), 1.0);
  add("base_footprint", "unnormalized", 0.0, 0.5);
  add("base_footprint", "odom", 0.0, 1.0);  // a loop
  writer.write(m);
  ASSERT_TRUE(eventually([&] { return listener.counter("bad_transforms") >= 3; }, 60s))
      << "waited for the three bad transforms to be refused";
  const auto good = tf.buffer().lookup("odom", "base_footprint", 7LL * 1000000000LL);
  ASSERT_TRUE(good) << good.error;
  EXPECT_NEAR(good.transform.translation().x(), 1.0, 1e-12);
  EXPECT_FALSE(tf.buffer().has_frame("nan_link"));
  EXPECT_FALSE(tf.buffer().has_frame("unnormalized"));
  // A lookup that /tf cannot answer is counted and reported, and gives nothing.
  EXPECT_FALSE(tf.lookup("odom", "camera_optical", 0, "test"));
  EXPECT_EQ(listener.counter("tf_lookup_failures"), 1u);
}

// One authority per frame: a stranger's transform of the robot's base is refused while the base's
// own publisher is matched, and taken once that publisher is gone (a restart takes over).
constexpr int kAuthorityDomain = 229;  // kDomain + 2 is another test's
TEST(TfListener, AFrameIsMovedOnlyByTheWriterThatGivesIt) {
  afford::dds::Node listener("listener", afford::test::loopback_node(kAuthorityDomain));
  afford::dds::TfListener tf(listener, {});
  afford::dds::Participant robot(afford::test::loopback_participant(kAuthorityDomain));
  afford::dds::Participant stranger(afford::test::loopback_participant(kAuthorityDomain));
  auto robot_writer =
      std::make_unique<afford::dds::Writer<tf2_msgs::msg::TFMessagePubSubType>>(robot, "/tf", "tf");
  afford::dds::Writer<tf2_msgs::msg::TFMessagePubSubType> stranger_writer(stranger, "/tf", "tf");
  ASSERT_TRUE(eventually(
      [&] { return robot_writer->matched_readers() > 0 && stranger_writer.matched_readers() > 0; }, 60s))
      << "waited for the listener's /tf";
  const auto base = [](double x, std::int32_t sec) {
    tf2_msgs::msg::TFMessage m;
    m.transforms().emplace_back();
    auto& t = m.transforms().back();
    t.header().stamp().sec(sec);
    t.header().frame_id("odom");
    t.child_frame_id("base_footprint");
    t.transform().translation().x(x);
    t.transform().rotation().w(1.0);
    return m;
  };
  const auto base_x = [&] {
    const auto found = tf.buffer().lookup("odom", "base_footprint", 0);
    return found ? found.transform.translation().x() : std::nan("");
  };
  auto own = base(1.0, 10);
  robot_writer->write(own);
  ASSERT_TRUE(eventually([&] { return base_x() == 1.0; }, 60s))
      << "waited for the robot's own base transform";
  auto forged = base(50.0, 11);
  stranger_writer.write(forged);
  ASSERT_TRUE(eventually([&] { return listener.counter("foreign_writer_samples") >= 1; }, 60s))
      << "waited for the stranger's transform to be refused";
  EXPECT_EQ(base_x(), 1.0) << "the stranger moved the robot's base";
  // The robot's publisher goes; the next writer of the frame is its authority.
  robot_writer.reset();
  ASSERT_TRUE(eventually(
      [&] {
        auto next = base(2.0, 12);
        stranger_writer.write(next);
        std::this_thread::sleep_for(50ms);
        return base_x() == 2.0;
      },
      60s))
      << "waited for the frame to be taken from its next writer once the first one was gone";
}
