// The project's topics, each once: its ROS 2 name, its message type and its QoS profile
// (qos/afford_qos.xml). A Reader or Writer made from a port can only be of the port's type, so a
// component cannot subscribe a topic with the wrong type or profile, and a topic is renamed in
// one place. The types are only declared here: a port costs no generated header.
#pragma once

namespace sensor_msgs::msg {
class PointCloud2PubSubType;
class ImuPubSubType;
}  // namespace sensor_msgs::msg
namespace geometry_msgs::msg {
class PoseStampedPubSubType;
}  // namespace geometry_msgs::msg
namespace octomap_msgs::msg {
class OctomapPubSubType;
}  // namespace octomap_msgs::msg
namespace visualization_msgs::msg {
class MarkerArrayPubSubType;
}  // namespace visualization_msgs::msg
namespace afford_msgs::msg {
class PrimitiveArrayPubSubType;
class SurfacePatchArrayPubSubType;
class AffordanceArrayPubSubType;
class GraspDemonstrationPubSubType;
class HypothesisArrayPubSubType;
class ReachRequestPubSubType;
class ReachPlanPubSubType;
class TaskRequestPubSubType;
class ComponentStatusPubSubType;
}  // namespace afford_msgs::msg

namespace afford::dds {

template <class PubSubType>
struct Port {
  const char* topic;  // the ROS 2 name
  const char* qos;    // the QoS profile
};

namespace ports {

// The camera (scene_source, or a ROS 2 driver remapped onto these names).
inline constexpr Port<sensor_msgs::msg::PointCloud2PubSubType> kCameraPoints{"/afford/camera/points", "sensor_stream"};
inline constexpr Port<sensor_msgs::msg::ImuPubSubType> kCameraImu{"/afford/camera/imu", "sensor_stream"};
inline constexpr Port<geometry_msgs::msg::PoseStampedPubSubType> kCameraPose{"/afford/camera/pose", "state"};
// Perception.
inline constexpr Port<afford_msgs::msg::PrimitiveArrayPubSubType> kPrimitives{"/afford/primitives", "state"};
inline constexpr Port<afford_msgs::msg::SurfacePatchArrayPubSubType> kPatches{"/afford/patches", "state"};
inline constexpr Port<octomap_msgs::msg::OctomapPubSubType> kOccupancy{"/afford/occupancy", "state"};
// Affordances: the hierarchy's and those learned from demonstration.
inline constexpr Port<afford_msgs::msg::AffordanceArrayPubSubType> kAffordances{"/afford/affordances", "state"};
inline constexpr Port<afford_msgs::msg::AffordanceArrayPubSubType> kLearnedGrasps{"/afford/learned_grasps", "state"};
inline constexpr Port<afford_msgs::msg::GraspDemonstrationPubSubType> kGraspDemonstrations{"/afford/grasp_demonstrations",
                                                                                           "command"};
// Fusion and reachability.
inline constexpr Port<afford_msgs::msg::HypothesisArrayPubSubType> kHypotheses{"/afford/hypotheses", "state"};
inline constexpr Port<afford_msgs::msg::HypothesisArrayPubSubType> kReachable{"/afford/reachable", "state"};
// Tasks and plans.
inline constexpr Port<afford_msgs::msg::TaskRequestPubSubType> kTask{"/afford/task", "command"};
inline constexpr Port<afford_msgs::msg::ReachRequestPubSubType> kReachRequest{"/afford/reach_request", "command"};
inline constexpr Port<afford_msgs::msg::ReachPlanPubSubType> kReachPlan{"/afford/reach_plan", "command"};
// The robot's stance when no /tf gives it.
inline constexpr Port<geometry_msgs::msg::PoseStampedPubSubType> kBasePose{"/afford/robot/base_pose", "state"};
// For people: rviz2 markers, and every node's heartbeat.
inline constexpr Port<visualization_msgs::msg::MarkerArrayPubSubType> kMarkers{"/afford/markers", "state"};
inline constexpr Port<visualization_msgs::msg::MarkerArrayPubSubType> kReachabilityMarkers{"/afford/reachability/markers",
                                                                                            "state"};
inline constexpr Port<afford_msgs::msg::ComponentStatusPubSubType> kStatus{"/afford/status", "status"};

}  // namespace ports
}  // namespace afford::dds
