// Generation of whole-body stability maps (whole-body paper III-B, eqs. 8-11): sample whole-body
// configurations, keep the valid ones (within joint limits, free of self-collision (FCL), above
// the ground, statically stable: the projected centre of mass inside the support polygon), and
// record per 6D cell of the end-effector pose the best stability (eq. 9) and manipulability.
//
// How a configuration is drawn: the feet that carry the robot are fixed on the ground of B (both
// for hand maps, one for foot maps: the paper's S_LeftHand and S_RightFoot); the pelvis pose is
// drawn around the support polygon's centre, the supporting legs follow from it by KDL's
// numerical inverse kinematics (the loop through the ground closes), and every other joint —
// torso, head, arms, a swinging leg — is drawn uniformly within its limits. Each pelvis pose is
// shared by `upper_body_per_pelvis` such draws, which keeps the inverse kinematics off the hot
// path.
//
// Work is split into chunks of `chunk_samples` draws, each with its own random stream from
// (seed, chunk index); cells keep the maximum, which does not depend on order. So a map is the
// same for a seed whatever the number of threads, and building N samples then refining to M
// gives the map built with M at once.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "afford/reachability/stability_map.hpp"
#include "afford/reachability/support.hpp"
#include "afford/robot/kinematic_chain.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::reachability {

// Pelvis poses relative to the support polygon's centre and the straight-leg height.
struct PelvisSampling {
  double x_range = 0.10;       // m, +-
  double y_range = 0.08;       // m, +-
  double lowest = 0.30;        // m below the straight-leg height
  double highest = 0.0;        // m above it (straight legs cannot rise)
  double roll = 0.25;          // rad, +-
  double pitch_back = 0.3;     // rad
  double pitch_forward = 0.7;  // rad (bending forward reaches lower and further)
  double yaw = 0.4;            // rad, +-
  template <class V>
  void visit(V& v) {
    v("x_range", x_range, "pelvis x offset from the support centre, +- [m]");
    v("y_range", y_range, "pelvis y offset from the support centre, +- [m]");
    v("lowest", lowest, "pelvis at most this far below the straight-leg height [m]");
    v("highest", highest, "pelvis at most this far above the straight-leg height [m]");
    v("roll", roll, "pelvis roll, +- [rad]");
    v("pitch_back", pitch_back, "pelvis pitch backwards [rad]");
    v("pitch_forward", pitch_forward, "pelvis pitch forwards [rad]");
    v("yaw", yaw, "pelvis yaw, +- [rad]");
  }
};

// The robot's legs: which links are the soles (tool frames on the ground, z into it) and the
// feet (their collision shapes give the footprints).
struct StanceParams {
  std::string left_sole = "l_sole";
  std::string right_sole = "r_sole";
  std::string left_foot = "l_foot";
  std::string right_foot = "r_foot";
  template <class V>
  void visit(V& v) {
    v("left_sole", left_sole, "left sole frame (on the ground, z into it)");
    v("right_sole", right_sole, "right sole frame");
    v("left_foot", left_foot, "left foot link (its shapes give the footprint)");
    v("right_foot", right_foot, "right foot link");
  }
};

struct MapBuildParams {
  std::string end_effector = "left_hand";
  std::string tip_link = "l_hand_tcp";
  std::string support = "both_feet";  // both_feet | left_foot | right_foot
  StanceParams stance;
  PelvisSampling pelvis;
  double position_resolution = 0.06;     // m: whole-body paper, footnote 2
  double orientation_resolution = 0.75;  // rad: whole-body paper, footnote 2
  std::uint64_t samples = 1000000;       // configurations to draw in total
  std::uint64_t seed = 1;
  int threads = 0;  // 0: all cores
  int upper_body_per_pelvis = 16;
  int chunk_samples = 4096;
  int prepass_samples = 20000;      // fixes bounds and manipulability scale of a new map
  double bounds_margin = 0.12;      // m around the pre-pass's end-effector positions
  double ground_tolerance = 0.005;  // m a link may dip below the ground (numerical slack)
  template <class V>
  void visit(V& v) {
    v("end_effector", end_effector, "name of the end effector the map is for");
    v("tip_link", tip_link, "URDF link whose pose is mapped (the tool frame)");
    v("support", support, "feet on the ground: both_feet | left_foot | right_foot");
    v("stance", stance, "soles and feet");
    v("pelvis", pelvis, "how pelvis poses are drawn");
    v("position_resolution", position_resolution, "voxel size [m] (whole-body paper: 0.06)");
    v("orientation_resolution", orientation_resolution, "orientation bin [rad] (whole-body paper: 0.75)");
    v("samples", samples, "configurations to draw in total");
    v("seed", seed, "random seed; the map is the same for a seed whatever the threads");
    v("threads", threads, "worker threads; 0 = all cores");
    v("upper_body_per_pelvis", upper_body_per_pelvis, "draws of the free joints per pelvis pose");
    v("chunk_samples", chunk_samples, "draws per work chunk (one random stream each)");
    v("prepass_samples", prepass_samples, "draws that fix a new map's bounds and manipulability scale");
    v("bounds_margin", bounds_margin, "margin around the pre-pass positions [m]");
    v("ground_tolerance", ground_tolerance, "how far a link may dip below the ground [m]");
  }
};

struct BuildProgress {
  std::uint64_t samples = 0, target = 0, valid = 0;
  std::uint64_t ik_failed = 0, self_collision = 0, ground = 0, unstable = 0, outside_bounds = 0;
  double seconds = 0.0;
};

// Why a configuration was kept or not.
enum class Verdict { Valid, OutOfLimits, SelfCollision, Ground, Unstable };
const char* to_string(Verdict verdict);

struct Evaluation {
  Verdict verdict = Verdict::Valid;
  double stability = 0.0;  // eq. 9, for valid configurations
  double manipulability = 0.0;
  Eigen::Isometry3d X_BE = Eigen::Isometry3d::Identity();
  Eigen::Vector3d p_BCm = Eigen::Vector3d::Zero();  // centre of mass in B
};

class MapBuilder {
 public:
  // Throws InvalidInput when a named link is missing, the support is unknown, or the soles are
  // not flat at the neutral configuration.
  MapBuilder(std::shared_ptr<const robot::RobotModel> model, MapBuildParams params);
  ~MapBuilder();

  const MapBuildParams& params() const { return params_; }
  const robot::RobotModel& model() const { return *model_; }
  const std::shared_ptr<const robot::RobotModel>& model_ptr() const { return model_; }
  const SupportPolygon& support_polygon() const { return polygon_; }
  // The fixed soles in B, and the pelvis pose X_BR with straight legs.
  const Eigen::Isometry3d& left_sole_pose() const { return X_B_left_sole_; }
  const Eigen::Isometry3d& right_sole_pose() const { return X_B_right_sole_; }
  const Eigen::Isometry3d& reference_pelvis_pose() const { return X_BR0_; }

  // Checks one whole-body configuration q with the root (pelvis) at X_BR: limits, self-collision,
  // ground, static stability (eq. 9 over the support polygon), and the end-effector pose.
  // Does not check that the supporting feet are where the polygon says: callers put them there.
  Evaluation evaluate(const Eigen::VectorXd& q, const Eigen::Isometry3d& X_BR) const;

  using ProgressCallback = std::function<void(const BuildProgress&)>;
  // A new map: the pre-pass fixes its bounds and manipulability scale, then params().samples
  // draws fill it. `stop` (may be null) ends the work after the current round of chunks; the map
  // then holds a whole prefix of chunks and extend() resumes it.
  StabilityMap build(const ProgressCallback& progress = {}, const std::atomic<bool>* stop = nullptr) const;
  // Draws from map.header().samples up to `target_samples` into `map` (resume or refine). The
  // map must be of this robot, end effector and support; throws InvalidInput otherwise.
  BuildProgress extend(StabilityMap& map, std::uint64_t target_samples, const ProgressCallback& progress = {},
                       const std::atomic<bool>* stop = nullptr) const;

 private:
  struct Worker;
  MapHeader new_header() const;
  std::vector<std::pair<std::string, std::string>> leg_chains() const;  // root -> supporting soles
  std::shared_ptr<const robot::RobotModel> model_;
  MapBuildParams params_;
  int tip_ = -1, left_sole_ = -1, right_sole_ = -1, left_foot_ = -1, right_foot_ = -1;
  std::vector<int> support_legs_;     // sole links whose legs follow the pelvis by IK
  std::vector<int> free_joints_;      // drawn uniformly
  std::vector<int> ground_excluded_;  // links allowed on the ground (supporting feet)
  Eigen::Isometry3d X_B_left_sole_, X_B_right_sole_, X_BR0_;
  SupportPolygon polygon_;
};

}  // namespace afford::reachability
