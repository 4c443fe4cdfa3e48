#include "afford/robot_state/robot_state_node.hpp"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "afford/common/error.hpp"
#include "afford/common/geometry.hpp"
#include "afford/dds/conversions.hpp"
#include "afford/dds/input.hpp"
#include "afford/robot/joint_state.hpp"
#include "afford/robot/robot_model.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace afford::robot_state {

namespace {

builtin_interfaces::msg::Time now_stamp() {
  builtin_interfaces::msg::Time t;
  dds::set_stamp(t, std::chrono::system_clock::now());
  return t;
}

}  // namespace

struct RobotStateNodeState {
  RobotStateNodeState(dds::Node& node, const RobotStateParams& p)
      : node(node),
        params(p),
        model(robot::RobotModel::from_urdf_file(p.robot.empty() ? robot::default_robot_path() : p.robot)),
        joints(*model),
        neutral(model->neutral_configuration()),
        static_writer(node.participant(), "/tf_static", "tf_static"),
        writer(node.participant(), "/tf", "tf") {
    require_input(!p.joint_states_topic.empty(), "joint_states_topic: must not be empty");
    publish_static();
    reader.emplace(
        node.participant(), p.joint_states_topic, "sensor_stream",
        [this](sensor_msgs::msg::JointState& m, const auto&) { on_joint_state(m); }, node.error_handler());
  }

  // The pose of each link in its parent link from a configuration (fixed joints included).
  geometry::Pose3 link_in_parent(const robot::LinkPoses& X_RL, std::size_t link) const {
    const int parent = model->links()[link].parent;
    const Eigen::Isometry3d X_PC = X_RL[static_cast<std::size_t>(parent)].inverse() * X_RL[link];
    return geometry::Pose3(Eigen::Matrix3d(X_PC.linear()), X_PC.translation());
  }

  void add(tf2_msgs::msg::TFMessage& m, const builtin_interfaces::msg::Time& stamp,
           const robot::LinkPoses& X_RL, std::size_t link) {
    m.transforms().emplace_back();
    auto& t = m.transforms().back();
    t.header().stamp(stamp);
    t.header().frame_id(params.frame_prefix +
                        model->links()[static_cast<std::size_t>(model->links()[link].parent)].name);
    t.child_frame_id(params.frame_prefix + model->links()[link].name);
    dds::to_msg(link_in_parent(X_RL, link), t.transform());
  }

  void publish_static() {
    robot::LinkPoses X_RL;
    model->forward_kinematics(neutral, X_RL);
    tf2_msgs::msg::TFMessage m;
    const auto stamp = now_stamp();
    for (std::size_t l = 0; l < model->num_links(); ++l) {
      if (model->links()[l].parent >= 0 && model->links()[l].joint < 0) add(m, stamp, X_RL, l);
    }
    static_writer.write(m);
    node.count("transforms_published", m.transforms().size());
    node.log().info("/tf_static: {} fixed joints of '{}'", m.transforms().size(), model->name());
  }

  void on_joint_state(sensor_msgs::msg::JointState& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const std::string why = joints.update(m.name(), m.position(), std::chrono::steady_clock::now());
    if (!why.empty()) {
      dds::reject_input(node, params.joint_states_topic, why, "joint state ignored");
      return;
    }
    node.count("joint_states");
    const auto& s = m.header().stamp();
    stamp = (s.sec() == 0 && s.nanosec() == 0) ? now_stamp() : s;
    pending = true;
    ready.notify_one();
  }

  bool publish_next(std::chrono::milliseconds timeout) {
    builtin_interfaces::msg::Time at;
    Eigen::VectorXd q;
    std::vector<bool> known(model->num_joints());
    {
      std::unique_lock<std::mutex> lock(mutex);
      if (!ready.wait_for(lock, timeout, [&] { return pending; })) return false;
      pending = false;
      at = stamp;
      q = joints.merged(neutral);
      for (std::size_t j = 0; j < known.size(); ++j) known[j] = joints.known(j);
    }
    robot::LinkPoses X_RL;
    model->forward_kinematics(q, X_RL);
    message.transforms().clear();
    for (std::size_t l = 0; l < model->num_links(); ++l) {
      const int j = model->links()[l].joint;
      if (model->links()[l].parent >= 0 && j >= 0 && known[static_cast<std::size_t>(j)])
        add(message, at, X_RL, l);
    }
    writer.write(message);
    node.count("transforms_published", message.transforms().size());
    return true;
  }

  dds::Node& node;
  RobotStateParams params;
  std::shared_ptr<const robot::RobotModel> model;
  robot::JointPositions joints;  // guarded by mutex
  Eigen::VectorXd neutral;
  dds::Writer<tf2_msgs::msg::TFMessagePubSubType> static_writer, writer;
  std::mutex mutex;
  std::condition_variable ready;
  bool pending = false;
  builtin_interfaces::msg::Time stamp;
  tf2_msgs::msg::TFMessage message;
  std::optional<dds::Reader<sensor_msgs::msg::JointStatePubSubType>> reader;
};

RobotStateNode::RobotStateNode(const RobotStateParams& params, const dds::NodeOptions& options) {
  node_ = std::make_unique<dds::Node>("robot_state", options);
  impl_ = std::make_unique<RobotStateNodeState>(*node_, params);
  node_->log().info("robot '{}' ({}): /tf from {}", impl_->model->name(), impl_->model->source(),
                    params.joint_states_topic);
}

RobotStateNode::~RobotStateNode() = default;

std::uint64_t RobotStateNode::run(std::uint64_t max_states) {
  return dds::run_frames(*node_, stop_, max_states,
                         [this] { return impl_->publish_next(std::chrono::milliseconds(100)); });
}

}  // namespace afford::robot_state
