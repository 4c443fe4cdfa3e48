// A robot from its URDF (DESIGN.md: common/ holds the robot model shared by reachability,
// execution planning and the reach planner): the kinematic tree and mass properties with Orocos
// KDL, collision geometry for FCL from the URDF's <collision> elements.
//
// The model is immutable after loading (DESIGN.md style rule 3); per-query state — joint values,
// link poses, solver scratch — belongs to the caller. Frames: R is the root link (for our
// humanoid the pelvis); X_RL[i] is the pose of link i in R. No KDL or FCL type appears here, so
// this header stays cheap to include; kinematic_chain.hpp has the KDL solvers.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace afford::robot {

using LinkPoses = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

struct Joint {
  std::string name;
  bool prismatic = false;
  double lower = 0.0, upper = 0.0;  // rad or m; continuous joints get [-pi, pi]
  double velocity = 0.0;            // rad/s or m/s; 0 when the URDF gives none
};

// One collision primitive of a link, in the link frame (URDF <collision><origin>).
struct CollisionShape {
  enum class Type { Box, Cylinder, Sphere };
  Type type = Type::Sphere;
  // Box: full sizes x, y, z; cylinder: radius, length (along its z), 0; sphere: radius, 0, 0.
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();
  Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
  double bounding_radius = 0.0;  // about X_LS's origin
};

struct Link {
  std::string name;
  int parent = -1;         // link index; -1 for the root
  int joint = -1;          // index into joints() of the joint from the parent; -1 if fixed/root
  std::string joint_name;  // the URDF joint from the parent, fixed ones included
  double mass = 0.0;       // kg
  Eigen::Vector3d p_LCm = Eigen::Vector3d::Zero();  // centre of mass in the link frame
  std::vector<CollisionShape> shapes;
};

// The humanoid shipped in the source tree (robots/afford_humanoid.urdf): the default robot.
std::string default_robot_path();

class RobotModel {
 public:
  // Throws InvalidInput naming the file and the element at fault: unreadable or malformed XML,
  // an unsupported joint type (floating, planar) or geometry (mesh), a revolute or prismatic
  // joint without valid limits, a negative or non-finite mass, a non-positive shape size.
  static std::shared_ptr<const RobotModel> from_urdf_file(const std::string& path);
  // `source` names the description in messages (a file name or a topic).
  static std::shared_ptr<const RobotModel> from_urdf_string(const std::string& urdf,
                                                            const std::string& source);

  const std::string& name() const { return name_; }
  const std::string& source() const { return source_; }
  // FNV-1a 64 of the robot's kinematics, masses and shapes (not of the file's text: comments and
  // formatting do not count): a map file records it so a map of another robot is refused.
  std::uint64_t description_hash() const { return hash_; }
  const std::string& urdf() const { return urdf_; }

  const std::vector<Joint>& joints() const { return joints_; }
  std::size_t num_joints() const { return joints_.size(); }
  const std::vector<Link>& links() const { return links_; }
  std::size_t num_links() const { return links_.size(); }
  // Throws InvalidInput naming the robot and the missing name; `role` says what it was wanted
  // for ("end effector 'left_hand'").
  int link_index(const std::string& link, const std::string& role = "link") const;
  int joint_index(const std::string& joint) const;
  bool has_link(const std::string& link) const;

  double total_mass() const { return total_mass_; }
  // Joint values at the middle of every range, clamped: a configuration inside the limits.
  Eigen::VectorXd neutral_configuration() const;
  // Joint values clamped into the limits.
  Eigen::VectorXd clamp(const Eigen::VectorXd& q) const;
  bool within_limits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

  // X_RL for every link: X_RP X_PJ Rot(axis, q) down the tree (the product KDL's segments form;
  // KinematicChain's KDL solvers agree, see the tests). Thread-safe; `X_RL` is resized on first
  // use and reused after.
  void forward_kinematics(const Eigen::VectorXd& q, LinkPoses& X_RL) const;
  // Centre of mass in R from the link poses: sum m_i X_RL[i] p_LCm[i] / M.
  Eigen::Vector3d center_of_mass(const LinkPoses& X_RL) const;

  // Self-collision with FCL between the shapes of the checked link pairs, chosen once per robot
  // as MoveIt's setup assistant chooses them: not adjacent (parent and child, skipping links
  // without geometry), not touching at the neutral configuration ("default" collisions), and
  // within kPairMargin of each other in at least one of kPairSamples configurations drawn
  // uniformly inside the limits (the others "never" collide). A bounding-sphere test skips far
  // pairs before FCL's narrow phase. Thread-safe: no state is kept. `colliding`, when given,
  // receives the first colliding pair of link indices.
  bool in_self_collision(const LinkPoses& X_RL, std::pair<int, int>* colliding = nullptr) const;
  // The same over `pairs` only (e.g. the checked pairs a motion can change).
  bool in_self_collision(const LinkPoses& X_RL, const std::vector<std::pair<int, int>>& pairs,
                         std::pair<int, int>* colliding = nullptr) const;
  // Every collision shape's pose, X_RS[shape_offset(l) + k] = X_RL[l] X_LS of link l's shape k,
  // and self-collision from them: a caller that needs the shapes' poses anyway (the reach
  // planner's environment checks) composes them once.
  void shape_poses(const LinkPoses& X_RL, LinkPoses& X_RS) const;
  std::size_t shape_offset(int link) const { return shape_offset_[static_cast<std::size_t>(link)]; }
  std::size_t num_shapes() const { return shape_offset_.back(); }
  bool shapes_in_self_collision(const LinkPoses& X_RS, const std::vector<std::pair<int, int>>& pairs,
                                std::pair<int, int>* colliding = nullptr) const;
  // A bound on the distance from R's origin of any point of link l's shapes, in every
  // configuration.
  double link_reach(int link) const { return link_reach_[static_cast<std::size_t>(link)]; }
  // The pairs checked, as (link, link) indices, and the pairs sampling found never near.
  const std::vector<std::pair<int, int>>& checked_link_pairs() const { return checked_pairs_; }
  const std::vector<std::pair<int, int>>& never_colliding_link_pairs() const { return never_pairs_; }
  static constexpr int kPairSamples = 2000;
  static constexpr double kPairMargin = 0.02;  // m
  // The lowest z in R over the shapes of every link except `excluded` (e.g. the feet on the
  // ground): a cheap ground-penetration test from the shapes' exact extents.
  double lowest_point(const LinkPoses& X_RL, const std::vector<int>& excluded) const;

  struct Internals;  // KDL tree and FCL geometry (robot_model.cpp, kinematic_chain.cpp)
  const Internals& internals() const { return *internals_; }

  ~RobotModel();
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

 private:
  RobotModel();
  void select_collision_pairs();
  std::string name_, source_, urdf_;
  std::uint64_t hash_ = 0;
  std::vector<Joint> joints_;
  std::vector<Link> links_;  // topological order: a parent before its children
  double total_mass_ = 0.0;
  std::vector<std::pair<int, int>> checked_pairs_, never_pairs_;
  std::vector<std::size_t> shape_offset_;  // per link, then the total
  std::vector<double> link_reach_;
  std::unique_ptr<Internals> internals_;
};

}  // namespace afford::robot
