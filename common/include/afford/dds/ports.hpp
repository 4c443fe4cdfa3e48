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
  const char* type;   // the ROS 2 type name, e.g. "afford_msgs/msg/PrimitiveArray"
};

// A port without its type: what a list of every port holds.
struct PortName {
  const char* topic;
  const char* qos;
  const char* type;
};
template <class PubSubType>
constexpr PortName name_of(const Port<PubSubType>& port) {
  return {port.topic, port.qos, port.type};
}

namespace ports {

// The camera (scene_source, or a ROS 2 driver remapped onto these names).
inline constexpr Port<sensor_msgs::msg::PointCloud2PubSubType> kCameraPoints{
    "/afford/camera/points", "sensor_stream", "sensor_msgs/msg/PointCloud2"};
inline constexpr Port<sensor_msgs::msg::ImuPubSubType> kCameraImu{"/afford/camera/imu", "sensor_stream",
                                                                  "sensor_msgs/msg/Imu"};
inline constexpr Port<geometry_msgs::msg::PoseStampedPubSubType> kCameraPose{"/afford/camera/pose", "state",
                                                                             "geometry_msgs/msg/PoseStamped"};
// Perception.
inline constexpr Port<afford_msgs::msg::PrimitiveArrayPubSubType> kPrimitives{
    "/afford/primitives", "state", "afford_msgs/msg/PrimitiveArray"};
inline constexpr Port<afford_msgs::msg::SurfacePatchArrayPubSubType> kPatches{
    "/afford/patches", "state", "afford_msgs/msg/SurfacePatchArray"};
inline constexpr Port<octomap_msgs::msg::OctomapPubSubType> kOccupancy{"/afford/occupancy", "state",
                                                                       "octomap_msgs/msg/Octomap"};
// Affordances: the hierarchy's and those learned from demonstration.
inline constexpr Port<afford_msgs::msg::AffordanceArrayPubSubType> kAffordances{
    "/afford/affordances", "state", "afford_msgs/msg/AffordanceArray"};
inline constexpr Port<afford_msgs::msg::AffordanceArrayPubSubType> kLearnedGrasps{
    "/afford/learned_grasps", "state", "afford_msgs/msg/AffordanceArray"};
inline constexpr Port<afford_msgs::msg::GraspDemonstrationPubSubType> kGraspDemonstrations{
    "/afford/grasp_demonstrations", "command", "afford_msgs/msg/GraspDemonstration"};
// Fusion and reachability.
inline constexpr Port<afford_msgs::msg::HypothesisArrayPubSubType> kHypotheses{
    "/afford/hypotheses", "state", "afford_msgs/msg/HypothesisArray"};
inline constexpr Port<afford_msgs::msg::HypothesisArrayPubSubType> kReachable{
    "/afford/reachable", "state", "afford_msgs/msg/HypothesisArray"};
// Tasks and plans.
inline constexpr Port<afford_msgs::msg::TaskRequestPubSubType> kTask{"/afford/task", "command",
                                                                     "afford_msgs/msg/TaskRequest"};
inline constexpr Port<afford_msgs::msg::ReachRequestPubSubType> kReachRequest{
    "/afford/reach_request", "command", "afford_msgs/msg/ReachRequest"};
inline constexpr Port<afford_msgs::msg::ReachPlanPubSubType> kReachPlan{"/afford/reach_plan", "command",
                                                                        "afford_msgs/msg/ReachPlan"};
// The robot's stance when no /tf gives it.
inline constexpr Port<geometry_msgs::msg::PoseStampedPubSubType> kBasePose{"/afford/robot/base_pose", "state",
                                                                           "geometry_msgs/msg/PoseStamped"};
// For people: rviz2 markers, and every node's heartbeat.
inline constexpr Port<visualization_msgs::msg::MarkerArrayPubSubType> kMarkers{
    "/afford/markers", "state", "visualization_msgs/msg/MarkerArray"};
inline constexpr Port<visualization_msgs::msg::MarkerArrayPubSubType> kReachabilityMarkers{
    "/afford/reachability/markers", "state", "visualization_msgs/msg/MarkerArray"};
inline constexpr Port<afford_msgs::msg::ComponentStatusPubSubType> kStatus{"/afford/status", "status",
                                                                           "afford_msgs/msg/ComponentStatus"};

// Every port above.
inline constexpr PortName kAll[] = {name_of(kCameraPoints),
                                    name_of(kCameraImu),
                                    name_of(kCameraPose),
                                    name_of(kPrimitives),
                                    name_of(kPatches),
                                    name_of(kOccupancy),
                                    name_of(kAffordances),
                                    name_of(kLearnedGrasps),
                                    name_of(kGraspDemonstrations),
                                    name_of(kHypotheses),
                                    name_of(kReachable),
                                    name_of(kTask),
                                    name_of(kReachRequest),
                                    name_of(kReachPlan),
                                    name_of(kBasePose),
                                    name_of(kMarkers),
                                    name_of(kReachabilityMarkers),
                                    name_of(kStatus)};

}  // namespace ports
}  // namespace afford::dds
