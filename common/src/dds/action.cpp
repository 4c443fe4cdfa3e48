#include "afford/dds/action.hpp"

#include <cstdio>
#include <random>

#include "afford/dds/conversions.hpp"
#include "afford/dds/follow_joint_trajectory.hpp"

namespace afford::dds {

GoalId random_goal_id() {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  GoalId id;
  for (std::size_t i = 0; i < id.size(); i += 8) {
    const std::uint64_t r = rng();
    for (std::size_t k = 0; k < 8; ++k) id[i + k] = static_cast<std::uint8_t>(r >> (8 * k));
  }
  id[6] = static_cast<std::uint8_t>((id[6] & 0x0F) | 0x40);  // version 4
  id[8] = static_cast<std::uint8_t>((id[8] & 0x3F) | 0x80);  // RFC 4122 variant
  return id;
}

std::string to_string(const GoalId& id) {
  std::string out;
  char byte[3];
  for (std::size_t i = 0; i < id.size(); ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    std::snprintf(byte, sizeof byte, "%02x", id[i]);
    out += byte;
  }
  return out;
}

const char* to_string(GoalStatus status) {
  switch (status) {
    case GoalStatus::Unknown:
      return "UNKNOWN";
    case GoalStatus::Accepted:
      return "ACCEPTED";
    case GoalStatus::Executing:
      return "EXECUTING";
    case GoalStatus::Canceling:
      return "CANCELING";
    case GoalStatus::Succeeded:
      return "SUCCEEDED";
    case GoalStatus::Canceled:
      return "CANCELED";
    case GoalStatus::Aborted:
      return "ABORTED";
  }
  return "UNKNOWN";
}

builtin_interfaces::msg::Time stamp_now() {
  builtin_interfaces::msg::Time t;
  set_stamp(t, std::chrono::system_clock::now());
  return t;
}

std::string action_part(const std::string& action, const char* part) {
  ros_to_dds_topic(action);  // throws for a name that is not an absolute ROS 2 name
  return action + "/_action/" + part;
}

std::string follow_joint_trajectory_error(std::int32_t error_code) {
  namespace C = control_msgs::action::FollowJointTrajectory_Result_Constants;
  switch (error_code) {
    case C::SUCCESSFUL:
      return "SUCCESSFUL";
    case C::INVALID_GOAL:
      return "INVALID_GOAL";
    case C::INVALID_JOINTS:
      return "INVALID_JOINTS";
    case C::OLD_HEADER_TIMESTAMP:
      return "OLD_HEADER_TIMESTAMP";
    case C::PATH_TOLERANCE_VIOLATED:
      return "PATH_TOLERANCE_VIOLATED";
    case C::GOAL_TOLERANCE_VIOLATED:
      return "GOAL_TOLERANCE_VIOLATED";
  }
  return std::to_string(error_code);
}

}  // namespace afford::dds
