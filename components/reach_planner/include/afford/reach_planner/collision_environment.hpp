// What the reach planner collides with: the scene's primitives as FCL shapes — planes as
// thin boxes over their boundary polygon's extent, on the far side of the surface from the robot
// (the side that is not free space), cylinders, spheres — the occupancy octree from
// /afford/occupancy as FCL's OcTree, and the robot itself (RobotModel::in_self_collision).
//
// Self-filter: the camera sees the robot's own arm, and the occupancy map holds it; the voxels
// the robot's links fill at its current configuration are carved before planning, so a start
// never collides with the robot's own image.
//
// Contact: at a grasp the hand touches its target, so the hand's links are excepted from the
// target's own primitives (and from any primitive whose surface passes within contact_margin of a
// grasp point: perception may split one surface into several primitives) while the hand is at the contact —
// its tool frame within contact_radius of its grasp position, which covers the approach from the pre-grasp
// pose — and the octree's voxels near those primitives' surfaces within carve_radius of each grasp position
// are carved out (they are the same surface, seen by the camera). Everywhere else the target is
// an obstacle like any other.
//
// Leaving a contact: a plan may start where the last one ended, a hand on the wall. The primitives
// a robot shape collides with in the start configuration (Contact::robot_configuration) are
// excepted for that shape while it stays within contact_radius of where it started, so the plan
// can move away; beyond that they are obstacles again.
//
// FCL and octomap stay in collision_environment.cpp; this header carries Eigen only.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/domain/primitive.hpp"
#include "afford/robot/robot_model.hpp"

namespace afford::reach_planner {

// A perceived primitive as an obstacle, in the world frame (afford_msgs/msg/Primitive).
struct ObstaclePrimitive {
  enum class Type { Plane, Cylinder, Sphere, Torus };
  std::uint32_t id = 0;
  Type type = Type::Plane;
  // Plane: z = normal; cylinder: z = axis; sphere: the centre; torus: the centre, z = axis.
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
  // Along X_WP's axes [m]; cylinder: extents.z() is its length.
  Eigen::Vector3d extents = Eigen::Vector3d::Zero();
  double radius = 0.0;        // cylinder and sphere; torus: to the tube's centre line
  double minor_radius = 0.0;  // torus: the tube's
  // Plane: boundary polygon in the world frame; its extent in the plane sizes the box (empty: the
  // extents are used).
  std::vector<Eigen::Vector3d> boundary;
  // Plane: perception's planar score (hierarchy paper eq. 1); 1 when unknown.
  double planar_score = 1.0;
};

// A perceived primitive (in the world frame) as an obstacle: planes keep their boundary and
// planar score, cylinders their radius, spheres and rings their centre (parameters) and radii.
ObstaclePrimitive to_obstacle(const domain::Primitive& p);

struct EnvironmentParams {
  double plane_thickness = 0.03;  // planes become boxes this thick behind their surface [m]
  double contact_radius = 0.12;   // "at the contact": tool frame within this of its grasp [m]
  double carve_radius = 0.25;     // voxels are carved within this of a grasp position [m]
  double contact_margin = 0.03;   // ... and within this of a contact primitive's surface [m]
  // With an occupancy map, planes scoring below this are left to its voxels: perception's mixed
  // planes (pixels of two surfaces, e.g. a valve rim and the wall behind it, planar score
  // 0.74-0.79 against >= 0.89 for real ones on the synthetic valve) span empty space.
  double min_planar_score = 0.85;
  // Clearance plans keep from the environment (the robot's moving shapes grown by it); the dense
  // re-check (1 cm steps) then cannot miss a contact between its samples. Verification uses 0.
  double padding = 0.01;
  // Self-filter: occupied voxels within this of the robot's own collision shapes at its current
  // configuration are the camera's image of the robot, not obstacles, and are carved (with the
  // voxel's half diagonal on top). Negative: no self-filter.
  double self_filter_padding = 0.02;
  template <class V>
  void visit(V& v) {
    v("plane_thickness", plane_thickness,
      "planes become boxes this thick, behind the surface seen from the robot [m]");
    v("contact_radius", contact_radius,
      "the hand is at the contact when its tool frame is this close to its grasp [m]");
    v("carve_radius", carve_radius,
      "occupied voxels near the contact primitives are carved this close to a grasp [m]");
    v("contact_margin", contact_margin, "occupied voxels this close to a contact primitive are carved [m]");
    v("min_planar_score", min_planar_score,
      "with occupancy: planes scoring below this are left to the voxels");
    v("padding", padding, "clearance plans keep from the environment [m]");
    v("self_filter_padding", self_filter_padding,
      "voxels this close to the robot's own links at its current configuration are carved [m]; negative: "
      "none");
  }
};

// The obstacles of one scene: the latest primitives and occupancy. Immutable once built; the
// planner takes a snapshot per request.
class ObstacleScene {
 public:
  // Throws InvalidInput naming the primitive and field at fault (non-finite pose, non-positive
  // radius, a plane without extent).
  ObstacleScene(std::vector<ObstaclePrimitive> primitives, const EnvironmentParams& params = {});
  ~ObstacleScene();
  ObstacleScene(ObstacleScene&&) noexcept;
  ObstacleScene& operator=(ObstacleScene&&) noexcept;

  // Octomap binary data (octomap_msgs/Octomap with binary = true, id "OcTree"), world frame.
  // Throws InvalidInput for another id, a bad resolution, or truncated data.
  void set_occupancy(const std::string& id, double resolution, const std::vector<std::int8_t>& data);
  bool has_occupancy() const;
  std::size_t occupied_voxels() const;

  const std::vector<ObstaclePrimitive>& primitives() const { return primitives_; }
  const EnvironmentParams& params() const { return params_; }

  struct Internals;
  const Internals& internals() const { return *internals_; }

 private:
  std::vector<ObstaclePrimitive> primitives_;
  EnvironmentParams params_;
  std::unique_ptr<Internals> internals_;
};

// The contact of one request: the target's primitives and, per end effector, its tool link, the
// links of its hand (excepted from those primitives at the contact) and its grasp position; and
// the robot's configuration now (the request's start), whose own image in the occupancy map is
// carved (EnvironmentParams::self_filter_padding; empty: nothing carved).
struct Contact {
  struct Hand {
    int tool_link = -1;
    std::vector<int> links;
    Eigen::Vector3d grasp_point = Eigen::Vector3d::Zero();  // world frame
  };
  std::vector<std::uint32_t> primitive_ids;
  std::vector<Hand> hands;
  Eigen::VectorXd robot_configuration;
};

// Collision checks of robot configurations against one scene, for one request. The robot's root
// (pelvis) stands at X_WR; only `moving_links` (those the planned joints move) are checked
// against the environment — the legs stand where the base pose says — and only self-collision
// pairs with a moving link are checked: the others keep the start's poses, which the caller
// checks once (RobotModel::in_self_collision). Keeps scratch: one per thread.
class CollisionChecker {
 public:
  CollisionChecker(std::shared_ptr<const robot::RobotModel> model, const Eigen::Isometry3d& X_WR,
                   const ObstacleScene& scene, std::vector<int> moving_links, Contact contact,
                   double padding = 0.0);
  // The same checker (environment, carved voxels, contact) with the robot's shapes grown by
  // `padding` instead: carving is done once per request.
  CollisionChecker(const CollisionChecker& other, double padding);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;

  // True when q (the model's full joint vector) is free of self-collision and of the
  // environment. `what`, when given, names the first collision found ("l_hand vs primitive 7").
  bool valid(const Eigen::VectorXd& q, std::string* what = nullptr);
  // Link poses in the robot's root frame R of the last valid() call.
  const robot::LinkPoses& link_poses() const { return X_RL_; }
  std::uint64_t checks() const { return checks_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  robot::LinkPoses X_RL_;
  std::uint64_t checks_ = 0;
};

// Links whose pose depends on any of `joints` (model joint indices): the joints' child links and
// everything below them.
std::vector<int> links_moved_by(const robot::RobotModel& model, const std::vector<int>& joints);
// `link` and every link below it.
std::vector<int> subtree_links(const robot::RobotModel& model, int link);

}  // namespace afford::reach_planner
