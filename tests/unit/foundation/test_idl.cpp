// Conformance of the generated IDL types: ROS 2 type names, no keys, CDR round trips, and the
// classic-CDR (XCDR1) byte layout ROS 2 Humble puts on the wire.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <set>
#include <string>

#define AFFORD_IDL_TYPES(X)                                      \
  X(builtin_interfaces, msg, Time)                                    \
  X(builtin_interfaces, msg, Duration)                                \
  X(std_msgs, msg, Header)                                            \
  X(std_msgs, msg, ColorRGBA)                                         \
  X(geometry_msgs, msg, Point)                                        \
  X(geometry_msgs, msg, Vector3)                                      \
  X(geometry_msgs, msg, Quaternion)                                   \
  X(geometry_msgs, msg, Pose)                                         \
  X(geometry_msgs, msg, PoseStamped)                                  \
  X(geometry_msgs, msg, PoseArray)                                    \
  X(geometry_msgs, msg, PoseWithCovariance)                           \
  X(geometry_msgs, msg, Transform)                                    \
  X(geometry_msgs, msg, TransformStamped)                             \
  X(sensor_msgs, msg, PointField)                                     \
  X(sensor_msgs, msg, PointCloud2)                                    \
  X(sensor_msgs, msg, Imu)                                            \
  X(sensor_msgs, msg, CompressedImage)                                \
  X(sensor_msgs, msg, JointState)                                     \
  X(tf2_msgs, msg, TFMessage)                                         \
  X(rmw_dds_common, msg, Gid)                                         \
  X(rmw_dds_common, msg, NodeEntitiesInfo)                            \
  X(rmw_dds_common, msg, ParticipantEntitiesInfo)                     \
  X(visualization_msgs, msg, UVCoordinate)                            \
  X(visualization_msgs, msg, MeshFile)                                \
  X(visualization_msgs, msg, Marker)                                  \
  X(visualization_msgs, msg, MarkerArray)                             \
  X(trajectory_msgs, msg, JointTrajectoryPoint)                       \
  X(trajectory_msgs, msg, JointTrajectory)                            \
  X(octomap_msgs, msg, Octomap)                                       \
  X(unique_identifier_msgs, msg, UUID)                          \
  X(action_msgs, msg, GoalInfo)                                 \
  X(action_msgs, msg, GoalStatus)                               \
  X(action_msgs, msg, GoalStatusArray)                          \
  X(action_msgs, srv, CancelGoal_Request)                       \
  X(action_msgs, srv, CancelGoal_Response)                      \
  X(geometry_msgs, msg, Twist)                                  \
  X(trajectory_msgs, msg, MultiDOFJointTrajectoryPoint)         \
  X(trajectory_msgs, msg, MultiDOFJointTrajectory)              \
  X(control_msgs, msg, JointTolerance)                          \
  X(control_msgs, msg, JointComponentTolerance)                 \
  X(control_msgs, action, FollowJointTrajectory_Goal)           \
  X(control_msgs, action, FollowJointTrajectory_Result)         \
  X(control_msgs, action, FollowJointTrajectory_Feedback)       \
  X(control_msgs, action, FollowJointTrajectory_SendGoal_Request)  \
  X(control_msgs, action, FollowJointTrajectory_SendGoal_Response) \
  X(control_msgs, action, FollowJointTrajectory_GetResult_Request) \
  X(control_msgs, action, FollowJointTrajectory_GetResult_Response) \
  X(control_msgs, action, FollowJointTrajectory_FeedbackMessage) \
  X(afford_msgs, msg, Primitive)                                      \
  X(afford_msgs, msg, PrimitiveArray)                                 \
  X(afford_msgs, msg, SurfacePatch)                                   \
  X(afford_msgs, msg, SurfacePatchArray)                              \
  X(afford_msgs, msg, Affordance)                                     \
  X(afford_msgs, msg, AffordanceArray)                                \
  X(afford_msgs, msg, AffordanceBelief)                               \
  X(afford_msgs, msg, EndEffectorStability)                           \
  X(afford_msgs, msg, ActionSample)                                   \
  X(afford_msgs, msg, Hypothesis)                                     \
  X(afford_msgs, msg, HypothesisArray)                                \
  X(afford_msgs, msg, TaskRequest)                                    \
  X(afford_msgs, msg, EndEffectorTarget)                              \
  X(afford_msgs, msg, ReachRequest)                                   \
  X(afford_msgs, msg, ReachPlan)                                      \
  X(afford_msgs, msg, Counter)                                        \
  X(afford_msgs, msg, ComponentStatus)                                \
  X(afford_msgs, msg, GraspDemonstration)

#include "afford_idl_includes.hpp"  // generated by tests/CMakeLists.txt: every *PubSubTypes.h

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class PubSubType>
std::vector<std::uint8_t> serialize(typename PubSubType::type& message) {
  PubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&message)());
  EXPECT_TRUE(type.serialize(&message, &payload));
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

template <class PubSubType>
typename PubSubType::type deserialize(const std::vector<std::uint8_t>& bytes) {
  PubSubType type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), payload.data);
  payload.length = static_cast<std::uint32_t>(bytes.size());
  typename PubSubType::type out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

struct TypeInfo {
  std::string ros_name;
  std::string dds_name;
  bool keyed;
  bool round_trips;
};

template <class PubSubType>
TypeInfo inspect(const std::string& ros_name) {
  PubSubType type;
  typename PubSubType::type message;
  const auto bytes = serialize<PubSubType>(message);
  auto copy = deserialize<PubSubType>(bytes);
  return {ros_name, type.getName(), type.m_isGetKeyDefined || PubSubType::type::isKeyDefined(),
          serialize<PubSubType>(copy) == bytes && copy == message};
}

std::vector<TypeInfo> all_types() {
  std::vector<TypeInfo> out;
#define AFFORD_INSPECT(pkg, kind, T) out.push_back(inspect<pkg::kind::T##PubSubType>(#pkg "/" #kind "/" #T));
  AFFORD_IDL_TYPES(AFFORD_INSPECT)
#undef AFFORD_INSPECT
  return out;
}

}  // namespace

TEST(Idl, EveryIdlFileIsCoveredByTheseTests) {
  // AFFORD_IDL_FILE_COUNT comes from CMake's glob over idl/: a new file must be added above. A
  // message is one file (pkg/msg/T.idl); a service's or an action's types (T_Request, T_Goal,
  // T_SendGoal_Request, ...) share the file pkg/srv/T.idl or pkg/action/T.idl.
  std::set<std::string> files;
  for (const auto& t : all_types()) files.insert(t.ros_name.substr(0, t.ros_name.find('_', t.ros_name.rfind('/'))));
  EXPECT_EQ(files.size(), std::size_t(AFFORD_IDL_FILE_COUNT));
}

TEST(Idl, TypeNamesFollowRos2Mangling) {
  for (const auto& t : all_types()) {
    // pkg/msg/T -> pkg::msg::dds_::T_, pkg/srv/T_Request -> pkg::srv::dds_::T_Request_, and
    // pkg/action/T_Goal -> pkg::action::dds_::T_Goal_ (rmw_fastrtps's names of a service's and
    // an action's types).
    const auto slash = t.ros_name.find('/');
    const auto last = t.ros_name.rfind('/');
    const std::string pkg = t.ros_name.substr(0, slash);
    const std::string kind = t.ros_name.substr(slash + 1, last - slash - 1);
    const std::string name = t.ros_name.substr(last + 1);
    EXPECT_EQ(t.dds_name, pkg + "::" + kind + "::dds_::" + name + "_") << t.ros_name;
  }
}

TEST(Idl, NoTypeIsKeyed) {
  for (const auto& t : all_types()) EXPECT_FALSE(t.keyed) << t.ros_name << " is keyed: ROS 2 cannot match it";
}

TEST(Idl, EveryTypeRoundTripsThroughCdr) {
  for (const auto& t : all_types()) EXPECT_TRUE(t.round_trips) << t.ros_name;
}

TEST(Idl, PointFieldHasRos2ClassicCdrLayout) {
  sensor_msgs::msg::PointField f;
  f.name("x");
  f.offset(4);
  f.datatype(sensor_msgs::msg::PointField_Constants::FLOAT32);
  f.count(1);
  const auto bytes = serialize<sensor_msgs::msg::PointFieldPubSubType>(f);
  // Encapsulation CDR_LE, string length 2 + "x\0", 2 bytes pad to 4, uint32 offset, uint8
  // datatype, 3 bytes pad, uint32 count: what rmw_fastrtps sends for this message.
  const std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, 0x00, 2, 0, 0, 0, 'x', 0, 0, 0,
                                              4,    0,    0,    0,    7, 0, 0, 0, 1,   0, 0, 0};
  ASSERT_EQ(bytes.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i == 10 || i == 11 || i == 17 || i == 18 || i == 19) continue;  // padding: any value
    EXPECT_EQ(bytes[i], expected[i]) << "byte " << i;
  }
}

TEST(Idl, JointStateHasRos2ClassicCdrLayout) {
  sensor_msgs::msg::JointState m;
  m.header().stamp().sec(1);
  m.header().stamp().nanosec(2);
  m.name({"j"});
  m.position({0.5});
  const auto bytes = serialize<sensor_msgs::msg::JointStatePubSubType>(m);
  // CDR_LE; stamp 1, 2; frame_id "" (length 1); 3 pad; name: 1 string of length 2 "j\0"; 2 pad;
  // position: 1 double, 8-aligned from the payload's start; velocity and effort empty. What
  // joint_state_broadcaster sends through rmw_fastrtps for this message.
  const std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, 0x00, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0,
                                              0,    1,    0,    0,    0, 2, 0, 0, 0, 'j', 0, 0, 0, 1, 0, 0, 0,
                                              0,    0,    0,    0,    0, 0, 0xE0, 0x3F, 0, 0, 0, 0, 0, 0, 0, 0};
  ASSERT_EQ(bytes.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i == 17 || i == 18 || i == 19 || i == 30 || i == 31) continue;  // padding: any value
    EXPECT_EQ(bytes[i], expected[i]) << "byte " << i;
  }
}

TEST(Idl, FilledMessagesRoundTripFieldByField) {
  sensor_msgs::msg::PointCloud2 cloud;
  cloud.header().stamp().sec(1700000000);
  cloud.header().stamp().nanosec(123456789);
  cloud.header().frame_id("camera_optical");
  cloud.height(2);
  cloud.width(3);
  cloud.fields().resize(2);
  cloud.fields()[1].name("label");
  cloud.fields()[1].datatype(6);
  cloud.point_step(16);
  cloud.row_step(48);
  cloud.data().assign(96, 0x5A);
  cloud.is_dense(true);
  const auto c = deserialize<sensor_msgs::msg::PointCloud2PubSubType>(serialize<sensor_msgs::msg::PointCloud2PubSubType>(cloud));
  EXPECT_EQ(c.header().stamp().nanosec(), 123456789u);
  EXPECT_EQ(c.header().frame_id(), "camera_optical");
  EXPECT_EQ(c.fields()[1].name(), "label");
  EXPECT_EQ(c.data().size(), 96u);
  EXPECT_TRUE(c == cloud);

  afford_msgs::msg::Hypothesis h;
  h.id(42);
  h.pose().covariance()[35] = 0.01;
  h.end_effector_poses().resize(2);
  h.end_effector_poses()[1].position().z(1.25);
  h.affordances().resize(1);
  h.affordances()[0].label("Bi-G-Op-Pr");
  h.affordances()[0].existence(0.75);
  h.stability().resize(1);
  h.stability()[0].end_effector("left_hand");
  h.hotspot(true);
  const auto g = deserialize<afford_msgs::msg::HypothesisPubSubType>(serialize<afford_msgs::msg::HypothesisPubSubType>(h));
  EXPECT_EQ(g.id(), 42u);
  EXPECT_DOUBLE_EQ(g.pose().covariance()[35], 0.01);
  EXPECT_DOUBLE_EQ(g.end_effector_poses()[1].position().z(), 1.25);
  EXPECT_EQ(g.affordances()[0].label(), "Bi-G-Op-Pr");
  EXPECT_TRUE(g.hotspot());
  EXPECT_TRUE(g == h);

  visualization_msgs::msg::Marker marker;
  marker.ns("afford");
  marker.type(visualization_msgs::msg::Marker_Constants::CYLINDER);
  marker.points().resize(3);
  marker.mesh_use_embedded_materials(true);
  const auto mk = deserialize<visualization_msgs::msg::MarkerPubSubType>(serialize<visualization_msgs::msg::MarkerPubSubType>(marker));
  EXPECT_TRUE(mk == marker);
  EXPECT_EQ(mk.type(), 3);
}
