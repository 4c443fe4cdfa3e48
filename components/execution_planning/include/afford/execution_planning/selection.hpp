// Execution planning: from a task to end-effector targets.
//
// A task names an affordance label of the hierarchy (Table II: "Bi-Tn", "G-Pr", "Sp", ...),
// optionally the end effectors to use and a region of interest. Among the reachable hypotheses
// (reachability's H_R, eq. 13) those that afford the label, lie in the region and are reachable
// by the allowed end effectors are scored
//
//     score = certainty x existence x stability
//
// (the hierarchy's certainty, fusion's HMM existence, reachability's eq. 12 stability: the best
// allowed end effector, or the weaker hand of a bimanual pair). Ties — certainties often saturate
// at exactly 1 — go to the hotspot (eq. 14), then to the hypothesis nearest the robot's base,
// then to the smaller id, so the choice is deterministic.
//
// A hypothesis is an action over a region: each of its samples is a place to take it, scored on
// its own (its certainty, its stability, its height), so a lean goes where a body leans on the
// wall, not where the wall's most certain sample happens to be.
//
// Targets: the grasp is the place's end-effector pose; the pre-grasp lies pre_grasp_distance
// back along its z (the grasp axis, into the contact). A bimanual pair gives the pose on the
// robot's left (larger y in the base frame) to the left hand.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/common/geometry.hpp"
#include "afford/domain/hypothesis.hpp"

namespace afford::execution_planning {

// ReachPlan's status codes (idl/afford_msgs/msg/ReachPlan.idl) that selection can give.
enum class SelectionStatus : std::uint8_t {
  Selected = 0,
  NoHypothesis = 1,
  NotReachable = 2,
  InvalidRequest = 5
};

// The hypotheses selection reads: /afford/reachable's, decoded once (afford/dds/domain_messages.hpp).
using Belief = domain::Belief;
using EndEffectorReach = domain::EndEffectorReach;
using Place = domain::Place;
using ReachableHypothesis = domain::HypothesisView;

// A target already tried: its hypothesis and where its first hand was to go.
struct Tried {
  std::uint64_t hypothesis_id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct Task {
  std::string request_id;
  std::string label;
  std::vector<std::string> end_effectors;  // empty: any that fits
  bool use_region = false;
  Eigen::Vector3d region_min = Eigen::Vector3d::Zero(), region_max = Eigen::Vector3d::Zero();  // world
};

struct SelectionParams {
  double pre_grasp_distance = 0.10;  // m back along the grasp axis
  // Places whose first pose lies this close to one already tried are left out: a neighbour of a
  // target the planner could not reach rarely fares better.
  double exclusion_radius = 0.10;
  std::string left_hand = "left_hand";
  std::string right_hand = "right_hand";
  // Where a body leans and pushes: the hands of these labels are preferred between hip and
  // shoulder height in B (the stability maps alone rate a hand above the head as well as one at
  // the chest when both are reachable). Outside that band the score is multiplied by
  // exp(-d^2 / 2 falloff^2), d the distance to the band; a task's region still bounds where it
  // looks. Defaults: the project's humanoid standing (hip joints 0.82 m, shoulders 1.36 m).
  std::vector<std::string> body_height_labels{"Ln", "Ps", "Bi-Ln", "Bi-Ps"};
  double hip_height = 0.82, shoulder_height = 1.36, height_falloff = 0.10;
  template <class V>
  void visit(V& v) {
    v("pre_grasp_distance", pre_grasp_distance, "pre-grasp pose this far back along the grasp axis [m]");
    v("exclusion_radius", exclusion_radius,
      "after a failed plan, skip places this close to the tried ones [m]");
    v("body_height_labels", body_height_labels,
      "labels whose hands are preferred between hip and shoulder height");
    v("hip_height", hip_height, "the hips' height in B [m]");
    v("shoulder_height", shoulder_height, "the shoulders' height in B [m]");
    v("height_falloff", height_falloff, "how fast the preference falls outside hip..shoulder [m]; 0: none");
    v("left_hand", left_hand, "end effector of the left hand");
    v("right_hand", right_hand, "end effector of the right hand");
  }
};

struct Target {
  std::string end_effector;
  geometry::Pose3 pre_grasp, grasp;  // world frame
};

struct Selection {
  SelectionStatus status = SelectionStatus::NoHypothesis;
  std::string reason;     // why nothing was selected, in words
  std::size_t index = 0;  // of the selected hypothesis in the input
  std::uint64_t hypothesis_id = 0;
  std::size_t sample = 0;  // the place chosen among its samples (0 without samples)
  double score = 0.0, certainty = 0.0, existence = 0.0, stability = 0.0;
  double body = 1.0;           // the hip-to-shoulder preference (1 for other labels)
  std::size_t candidates = 0;  // places that fitted
  std::vector<Target> targets;
  std::vector<std::uint32_t> contact_primitive_ids;
};

bool is_bimanual(const std::string& label);

// The best place for `task` at base pose X_WB: each sample of each hypothesis is scored as above
// with its own certainty and stability (a hypothesis without samples is one place). Places within
// exclusion_radius of a tried one are left out, and so are sample-less hypotheses tried before.
Selection select(const std::vector<ReachableHypothesis>& hypotheses, const Task& task,
                 const geometry::Pose3& X_WB, const SelectionParams& params,
                 const std::vector<Tried>& tried = {});

}  // namespace afford::execution_planning
