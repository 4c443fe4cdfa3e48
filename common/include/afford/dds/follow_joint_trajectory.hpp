// control_msgs/action/FollowJointTrajectory as an action type of action.hpp: the action of
// ros2_control's joint_trajectory_controller (usually /<controller>/follow_joint_trajectory).
#pragma once

#include "control_msgs/action/FollowJointTrajectoryPubSubTypes.h"

namespace afford::dds {

struct FollowJointTrajectoryAction {
  using Goal = control_msgs::action::FollowJointTrajectory_Goal;
  using Result = control_msgs::action::FollowJointTrajectory_Result;
  using Feedback = control_msgs::action::FollowJointTrajectory_Feedback;
  using SendGoalRequest = control_msgs::action::FollowJointTrajectory_SendGoal_RequestPubSubType;
  using SendGoalResponse = control_msgs::action::FollowJointTrajectory_SendGoal_ResponsePubSubType;
  using GetResultRequest = control_msgs::action::FollowJointTrajectory_GetResult_RequestPubSubType;
  using GetResultResponse = control_msgs::action::FollowJointTrajectory_GetResult_ResponsePubSubType;
  using FeedbackMessage = control_msgs::action::FollowJointTrajectory_FeedbackMessagePubSubType;
};

// control_msgs's result codes (FollowJointTrajectory_Result error_code) by name:
// "SUCCESSFUL", "INVALID_GOAL", ..., or the number.
std::string follow_joint_trajectory_error(std::int32_t error_code);

}  // namespace afford::dds
