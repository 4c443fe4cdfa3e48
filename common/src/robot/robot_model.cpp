// URDF (urdfdom) -> KDL tree, mass properties and FCL shapes; forward kinematics, centre of mass
// and self-collision.
#include "afford/robot/robot_model.hpp"
#include "afford/robot/collision_geometry.hpp"

#include <console_bridge/console.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/common/hash.hpp"
#include "afford/common/log.hpp"
#include "internals.hpp"

namespace afford::robot {

std::string default_robot_path() { return std::string(AFFORD_SOURCE_DIR) + "/robots/afford_humanoid.urdf"; }
namespace {

// Collects urdfdom's console_bridge messages while it parses, so an exception can say what
// urdfdom found wrong (it names the element) instead of only printing it.
class CapturingOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

KDL::Frame to_kdl(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w),
                    KDL::Vector(pose.position.x, pose.position.y, pose.position.z));
}

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

using Isometries = std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>>;

bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

// The link's mass, centre of mass and rotational inertia (into `out`), as KDL's inertia about the
// link origin in link axes.
KDL::RigidBodyInertia link_inertia(const urdf::Link& link, Link& out, const std::string& at) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const auto& inertial = *link.inertial;
  require_input(std::isfinite(inertial.mass) && inertial.mass >= 0.0,
                at + ": <mass value> must be finite and >= 0, got " + std::to_string(inertial.mass));
  out.mass = inertial.mass;
  const Eigen::Isometry3d X_LI = to_eigen(inertial.origin);
  out.p_LCm = X_LI.translation();
  Eigen::Matrix3d I_I;
  I_I << inertial.ixx, inertial.ixy, inertial.ixz, inertial.ixy, inertial.iyy, inertial.iyz, inertial.ixz,
      inertial.iyz, inertial.izz;
  require_input(I_I.allFinite(), at + ": <inertia> has a non-finite entry");
  const Eigen::Matrix3d I_L = X_LI.linear() * I_I * X_LI.linear().transpose();
  return KDL::RigidBodyInertia(
      inertial.mass, KDL::Vector(out.p_LCm.x(), out.p_LCm.y(), out.p_LCm.z()),
      KDL::RotationalInertia(I_L(0, 0), I_L(1, 1), I_L(2, 2), I_L(0, 1), I_L(0, 2), I_L(1, 2)));
}

// A <collision> element's shape; boxes, cylinders and spheres only.
CollisionShape collision_shape(const urdf::Collision& collision, const std::string& element) {
  CollisionShape shape;
  shape.X_LS = to_eigen(collision.origin);
  switch (collision.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& box = static_cast<const urdf::Box&>(*collision.geometry);
      shape.type = CollisionShape::Type::Box;
      shape.dimensions = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
      require_input(finite_positive(box.dim.x) && finite_positive(box.dim.y) && finite_positive(box.dim.z),
                    element + ": <box size> must be three positive numbers");
      shape.bounding_radius = 0.5 * shape.dimensions.norm();
      return shape;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision.geometry);
      require_input(finite_positive(cylinder.radius) && finite_positive(cylinder.length),
                    element + ": <cylinder> radius and length must be positive");
      shape.type = CollisionShape::Type::Cylinder;
      shape.dimensions = Eigen::Vector3d(cylinder.radius, cylinder.length, 0.0);
      shape.bounding_radius = std::hypot(cylinder.radius, 0.5 * cylinder.length);
      return shape;
    }
    case urdf::Geometry::SPHERE: {
      const auto& sphere = static_cast<const urdf::Sphere&>(*collision.geometry);
      require_input(finite_positive(sphere.radius), element + ": <sphere radius> must be positive");
      shape.type = CollisionShape::Type::Sphere;
      shape.dimensions = Eigen::Vector3d(sphere.radius, 0.0, 0.0);
      shape.bounding_radius = sphere.radius;
      return shape;
    }
    default:
      throw InvalidInput(element +
                         ": only <box>, <cylinder> and <sphere> collision geometry is "
                         "supported (meshes would need a mesh loader); approximate it with those");
  }
}

// A movable joint (revolute, continuous, prismatic) with its limits, or nullopt for a fixed one;
// `kdl_joint` receives KDL's joint, whose axis is in the parent frame at the joint origin.
std::optional<Joint> movable_joint(const urdf::Joint& joint, const std::string& jat, KDL::Joint& kdl_joint) {
  const KDL::Frame X_PJ = to_kdl(joint.parent_to_joint_origin_transform);
  const KDL::Vector axis(joint.axis.x, joint.axis.y, joint.axis.z);
  kdl_joint = KDL::Joint(joint.name, KDL::Joint::Fixed);
  if (joint.type == urdf::Joint::FIXED) return std::nullopt;
  if (joint.type != urdf::Joint::REVOLUTE && joint.type != urdf::Joint::CONTINUOUS &&
      joint.type != urdf::Joint::PRISMATIC) {
    throw InvalidInput(jat +
                       ": floating, planar and unknown joints are not supported (the root link is the "
                       "floating base)");
  }
  require_input(axis.Norm() > 1e-9, jat + ": <axis> must not be zero");
  Joint j;
  j.name = joint.name;
  j.prismatic = joint.type == urdf::Joint::PRISMATIC;
  if (joint.type == urdf::Joint::CONTINUOUS) {
    j.lower = -M_PI;
    j.upper = M_PI;
  } else {
    require_input(
        joint.limits != nullptr,
        jat + ": a " + std::string(j.prismatic ? "prismatic" : "revolute") + " joint needs <limit>");
    j.lower = joint.limits->lower;
    j.upper = joint.limits->upper;
    require_input(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper,
                  jat + ": <limit lower upper> must be finite with lower < upper, got [" +
                      std::to_string(j.lower) + ", " + std::to_string(j.upper) + "]");
  }
  if (joint.limits) j.velocity = joint.limits->velocity;
  require_input(std::isfinite(j.velocity) && j.velocity >= 0.0,
                jat + ": <limit velocity> must be finite and >= 0");
  kdl_joint = KDL::Joint(joint.name, X_PJ.p, X_PJ.M * axis,
                         j.prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
  return j;
}

// The description hash covers what the robot is, not how its file is written: links, joints
// (type, origin, axis, limits), masses, centres of mass and collision shapes, so comments and
// formatting do not invalidate its maps.
std::uint64_t hash_of_description(const std::vector<Link>& links, const std::vector<Joint>& joints,
                                  const Isometries& X_PJ, const std::vector<Eigen::Vector3d>& axes) {
  std::ostringstream canonical;
  canonical.precision(17);
  for (std::size_t i = 0; i < links.size(); ++i) {
    const Link& l = links[i];
    canonical << l.name << '|' << l.parent << '|' << l.joint_name << '|' << l.mass << '|'
              << l.p_LCm.transpose() << '|' << X_PJ[i].matrix().reshaped().transpose() << '|'
              << axes[i].transpose() << '|';
    if (l.joint >= 0) {
      const Joint& j = joints[l.joint];
      canonical << j.prismatic << ' ' << j.lower << ' ' << j.upper << ' ' << j.velocity << '|';
    }
    for (const auto& shape : l.shapes)
      canonical << static_cast<int>(shape.type) << ' ' << shape.dimensions.transpose() << ' '
                << shape.X_LS.matrix().reshaped().transpose() << ';';
    canonical << '\n';
  }
  const std::string text = canonical.str();
  return fnv1a64(text.data(), text.size());
}

// Reach bounds: the joint origin offsets from the root down to each link (fixed by the
// description: a revolute joint turns about its origin; a prismatic one adds its travel), plus
// the link's shapes' extent.
std::vector<double> reach_bounds(const std::vector<Link>& links, const std::vector<Joint>& joints,
                                 const Isometries& X_PJ) {
  std::vector<double> chain(links.size(), 0.0), out(links.size(), 0.0);
  for (std::size_t i = 1; i < links.size(); ++i) {
    const Link& l = links[i];
    double travel = 0.0;
    if (l.joint >= 0 && joints[l.joint].prismatic)
      travel = std::max(std::abs(joints[l.joint].lower), std::abs(joints[l.joint].upper));
    chain[i] = chain[l.parent] + X_PJ[i].translation().norm() + travel;
  }
  for (std::size_t i = 0; i < links.size(); ++i) {
    double extent = 0.0;
    for (const auto& shape : links[i].shapes)
      extent = std::max(extent, shape.X_LS.translation().norm() + shape.bounding_radius);
    out[i] = chain[i] + extent;
  }
  return out;
}

using LinkPairs = std::vector<std::pair<int, int>>;
using LinkGeometry = std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>>;

// Every pair of links with geometry except adjacent ones (parent and child, skipping links
// without geometry: their joint touches), counted in `adjacent`.
LinkPairs non_adjacent_pairs(const std::vector<Link>& links, std::size_t& adjacent) {
  const auto nearest_with_geometry = [&](int link) {
    int p = links[link].parent;
    while (p >= 0 && links[p].shapes.empty()) p = links[p].parent;
    return p;
  };
  LinkPairs out;
  for (int a = 0; a < static_cast<int>(links.size()); ++a) {
    if (links[a].shapes.empty()) continue;
    for (int b = a + 1; b < static_cast<int>(links.size()); ++b) {
      if (links[b].shapes.empty()) continue;
      if (nearest_with_geometry(a) == b || nearest_with_geometry(b) == a) {
        ++adjacent;
        continue;
      }
      out.emplace_back(a, b);
    }
  }
  return out;
}

// Whether each pair comes within kPairMargin in some configuration: kPairSamples uniform samples
// inside the joint limits with every shape grown by the margin, then, for the pairs that never
// did, a descent on their exact distance from the samples that came closest.
class NearPairSearch {
 public:
  NearPairSearch(const RobotModel& model, const LinkGeometry& exact)
      : model_(model), links_(model.links()), exact_(exact) {
    grown_.resize(links_.size());
    for (std::size_t l = 0; l < links_.size(); ++l)
      for (const auto& shape : links_[l].shapes)
        grown_[l].push_back(grown_geometry(shape, RobotModel::kPairMargin));
  }

  std::vector<bool> near(const LinkPairs& pairs) {
    std::vector<bool> out(pairs.size(), false);
    std::vector<std::array<Closest, kStarts>> closest(pairs.size());
    sample(pairs, out, closest);
    // Pairs that touch only in a corner of the joint space (a foot kicked up to a lowered hand)
    // are rare among uniform samples: from each pair's closest samples, a descent over the
    // joints that move either link finds whether they come within the margin.
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (!out[k]) out[k] = descend(pairs[k], closest[k]);
    }
    return out;
  }

 private:
  static constexpr int kStarts = 2;
  struct Closest {
    double clearance = std::numeric_limits<double>::infinity();
    Eigen::VectorXd q;
  };

  // Whether links a and b, grown by the margin, touch at X; `clearance` receives the smallest gap
  // between their shapes' bounding spheres.
  bool shapes_near(const LinkPoses& X, int a, int b, double* clearance) const {
    const fcl::CollisionRequestd request;
    for (std::size_t i = 0; i < links_[a].shapes.size(); ++i) {
      const CollisionShape& sa = links_[a].shapes[i];
      const Eigen::Isometry3d X_RA = X[a] * sa.X_LS;
      for (std::size_t j = 0; j < links_[b].shapes.size(); ++j) {
        const CollisionShape& sb = links_[b].shapes[j];
        const Eigen::Isometry3d X_RB = X[b] * sb.X_LS;
        const double gap =
            (X_RA.translation() - X_RB.translation()).norm() - sa.bounding_radius - sb.bounding_radius;
        *clearance = std::min(*clearance, gap);
        // A grown box's half diagonal grows by sqrt(3) margin.
        if (gap > 2 * std::sqrt(3.0) * RobotModel::kPairMargin) continue;
        fcl::CollisionResultd result;
        if (fcl::collide(grown_[a][i].get(), X_RA, grown_[b][j].get(), X_RB, request, result) > 0)
          return true;
      }
    }
    return false;
  }

  // The exact distance between links a and b at X (FCL).
  double distance(const LinkPoses& X, int a, int b) const {
    const fcl::DistanceRequestd request;
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < links_[a].shapes.size(); ++i)
      for (std::size_t j = 0; j < links_[b].shapes.size(); ++j) {
        fcl::DistanceResultd result;
        d = std::min(d, fcl::distance(exact_[a][i].get(), X[a] * links_[a].shapes[i].X_LS, exact_[b][j].get(),
                                      X[b] * links_[b].shapes[j].X_LS, request, result));
      }
    return d;
  }

  // Uniform samples; per pair the samples that came closest (by bounding spheres) are kept.
  void sample(const LinkPairs& pairs, std::vector<bool>& near,
              std::vector<std::array<Closest, kStarts>>& closest) {
    const auto& joints = model_.joints();
    Eigen::VectorXd q(joints.size());
    for (int s = 0; s < RobotModel::kPairSamples; ++s) {
      for (std::size_t j = 0; j < joints.size(); ++j)
        q[j] = std::uniform_real_distribution<double>(joints[j].lower, joints[j].upper)(rng_);
      model_.forward_kinematics(q, X_RL_);
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (near[k]) continue;
        double clearance = std::numeric_limits<double>::infinity();
        near[k] = shapes_near(X_RL_, pairs[k].first, pairs[k].second, &clearance);
        auto& kept = closest[k];
        if (clearance < kept.back().clearance) {
          kept.back() = {clearance, q};
          std::sort(kept.begin(), kept.end(),
                    [](const Closest& x, const Closest& y) { return x.clearance < y.clearance; });
        }
      }
    }
  }

  bool descend(const std::pair<int, int>& pair, const std::array<Closest, kStarts>& starts) {
    const auto [a, b] = pair;
    const auto& joints = model_.joints();
    std::vector<int> moving;
    for (int l : {a, b})
      for (int x = l; x >= 0; x = links_[x].parent)
        if (links_[x].joint >= 0 && std::find(moving.begin(), moving.end(), links_[x].joint) == moving.end())
          moving.push_back(links_[x].joint);
    if (moving.empty()) return false;
    std::uniform_int_distribution<std::size_t> pick(0, moving.size() - 1);
    for (const Closest& from : starts) {
      if (from.q.size() == 0) break;
      Eigen::VectorXd x = from.q;
      model_.forward_kinematics(x, X_RL_);
      double d = distance(X_RL_, a, b), step = 0.5;
      for (int it = 0, failures = 0; it < 250 && step > 1e-3; ++it) {
        const int j = moving[pick(rng_)];
        Eigen::VectorXd y = x;
        y[j] = std::clamp(y[j] + std::normal_distribution<double>(0.0, step)(rng_), joints[j].lower,
                          joints[j].upper);
        model_.forward_kinematics(y, X_RL_);
        const double e = distance(X_RL_, a, b);
        if (e < d) {
          x = y;
          d = e;
          failures = 0;
          if (d <= RobotModel::kPairMargin) return true;
        } else if (++failures == 20) {
          step *= 0.5;
          failures = 0;
        }
      }
    }
    return false;
  }

  const RobotModel& model_;
  const std::vector<Link>& links_;
  const LinkGeometry& exact_;
  LinkGeometry grown_;
  std::mt19937_64 rng_{0x5eedc0111de5ull};
  LinkPoses X_RL_;
};

}  // namespace

RobotModel::RobotModel() : internals_(std::make_unique<Internals>()) {}
RobotModel::~RobotModel() = default;

std::shared_ptr<const RobotModel> RobotModel::from_urdf_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  require_input(in.good(), "cannot open URDF file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return from_urdf_string(text.str(), path);
}

std::shared_ptr<const RobotModel> RobotModel::from_urdf_string(const std::string& urdf_text,
                                                               const std::string& source) {
  const std::string where = "URDF '" + source + "'";
  require_input(!urdf_text.empty(), where + " is empty");
  CapturingOutput capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDF(urdf_text);
  console_bridge::restorePreviousOutputHandler();
  require_input(parsed != nullptr,
                where + " is not a valid robot description: " +
                    (capture.messages.empty() ? std::string("urdfdom rejected it") : capture.messages));
  require_input(parsed->getRoot() != nullptr, where + " has no root link");

  std::shared_ptr<RobotModel> model(new RobotModel());
  model->name_ = parsed->getName();
  model->source_ = source;
  model->urdf_ = urdf_text;
  Internals& in = *model->internals_;
  in.tree = KDL::Tree(parsed->getRoot()->name);

  // Depth-first from the root keeps links in topological order.
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                        int parent) {
    Link out;
    out.name = link->name;
    out.parent = parent;
    const std::string at = where + ", link '" + link->name + "'";
    const KDL::RigidBodyInertia inertia = link_inertia(*link, out, at);
    in.geometry.resize(model->links_.size() + 1);
    for (std::size_t k = 0; k < link->collision_array.size(); ++k) {
      const auto& collision = link->collision_array[k];
      if (!collision || !collision->geometry) continue;
      out.shapes.push_back(collision_shape(*collision, at + ", <collision> " + std::to_string(k + 1)));
      in.geometry[model->links_.size()].push_back(grown_geometry(out.shapes.back(), 0.0));
    }
    Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    if (parent >= 0) {
      const auto& joint = *link->parent_joint;
      out.joint_name = joint.name;
      X_PJ = to_eigen(joint.parent_to_joint_origin_transform);
      KDL::Joint kdl_joint;
      if (auto j = movable_joint(joint, where + ", joint '" + joint.name + "'", kdl_joint)) {
        out.joint = static_cast<int>(model->joints_.size());
        axis = Eigen::Vector3d(joint.axis.x, joint.axis.y, joint.axis.z).normalized();
        model->joints_.push_back(*j);
      }
      in.tree.addSegment(
          KDL::Segment(link->name, kdl_joint, to_kdl(joint.parent_to_joint_origin_transform), inertia),
          model->links_[parent].name);
    }
    const int self = static_cast<int>(model->links_.size());
    model->links_.push_back(out);
    in.X_PJ.push_back(X_PJ);
    in.axis.push_back(axis);
    in.geometry.resize(model->links_.size());
    for (const auto& child : link->child_links) visit(child, self);
  };
  visit(parsed->getRoot(), -1);

  for (const auto& link : model->links_) model->total_mass_ += link.mass;
  model->hash_ = hash_of_description(model->links_, model->joints_, in.X_PJ, in.axis);
  require_input(model->total_mass_ > 0.0, where + ": the robot has no mass (no <inertial> with mass > 0)");
  model->shape_offset_.assign(1, 0);
  for (const auto& l : model->links_)
    model->shape_offset_.push_back(model->shape_offset_.back() + l.shapes.size());
  model->select_collision_pairs();
  model->link_reach_ = reach_bounds(model->links_, model->joints_, in.X_PJ);
  return model;
}

std::shared_ptr<fcl::CollisionGeometryd> grown_geometry(const CollisionShape& shape, double margin) {
  const Eigen::Vector3d& d = shape.dimensions;
  std::shared_ptr<fcl::CollisionGeometryd> g;
  switch (shape.type) {
    case CollisionShape::Type::Box:
      g = std::make_shared<fcl::Boxd>(d.x() + 2 * margin, d.y() + 2 * margin, d.z() + 2 * margin);
      break;
    case CollisionShape::Type::Cylinder:
      g = std::make_shared<fcl::Cylinderd>(d.x() + margin, d.y() + 2 * margin);
      break;
    case CollisionShape::Type::Sphere:
      g = std::make_shared<fcl::Sphered>(d.x() + margin);
      break;
  }
  g->computeLocalAABB();
  return g;
}

void RobotModel::select_collision_pairs() {
  // The pairs self-collision checks, as MoveIt's setup assistant chooses them: every pair of
  // links with geometry except
  //  - adjacent ones (parent and child, skipping links without geometry): their joint touches;
  //  - pairs touching at the neutral configuration ("default" collisions);
  //  - pairs that never come within kPairMargin of each other ("never" collisions): not in
  //    kPairSamples configurations drawn uniformly inside the joint limits, nor in a descent on
  //    their exact distance from the samples that came closest (NearPairSearch). The margin makes
  //    the search conservative.
  std::size_t adjacent = 0;
  const LinkPairs candidates = non_adjacent_pairs(links_, adjacent);
  LinkPoses X_RL;
  forward_kinematics(neutral_configuration(), X_RL);
  LinkPairs apart;
  std::string touching;
  for (const auto& pair : candidates) {
    if (in_self_collision(X_RL, {pair})) {
      touching += (touching.empty() ? "" : ", ") + links_[pair.first].name + "/" + links_[pair.second].name;
    } else {
      apart.push_back(pair);
    }
  }
  const std::vector<bool> near = NearPairSearch(*this, internals_->geometry).near(apart);
  checked_pairs_.clear();
  never_pairs_.clear();
  for (std::size_t k = 0; k < apart.size(); ++k)
    (near[k] ? checked_pairs_ : never_pairs_).push_back(apart[k]);
  const auto log = log::get("robot");
  if (!touching.empty())
    log->warn("{}: link pairs touching at the neutral configuration are not checked: {}", source_, touching);
  log->debug(
      "{}: {} link pairs checked for self-collision; not checked: {} adjacent, {} touching at neutral, {} "
      "never "
      "within {} m in {} sampled configurations",
      source_, checked_pairs_.size(), adjacent, candidates.size() - apart.size(), never_pairs_.size(),
      kPairMargin, kPairSamples);
}

int RobotModel::link_index(const std::string& link, const std::string& role) const {
  for (std::size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == link) return static_cast<int>(i);
  throw InvalidInput("robot '" + name_ + "' (" + source_ + ") has no link '" + link + "' for " + role);
}

bool RobotModel::has_link(const std::string& link) const {
  for (const auto& l : links_)
    if (l.name == link) return true;
  return false;
}

int RobotModel::joint_index(const std::string& joint) const {
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (joints_[i].name == joint) return static_cast<int>(i);
  throw InvalidInput("robot '" + name_ + "' (" + source_ + ") has no movable joint '" + joint + "'");
}

Eigen::VectorXd RobotModel::neutral_configuration() const {
  Eigen::VectorXd q(joints_.size());
  for (std::size_t i = 0; i < joints_.size(); ++i) q[i] = std::clamp(0.0, joints_[i].lower, joints_[i].upper);
  return q;
}

Eigen::VectorXd RobotModel::clamp(const Eigen::VectorXd& q) const {
  AFFORD_DEMAND(static_cast<std::size_t>(q.size()) == joints_.size());
  Eigen::VectorXd out = q;
  for (std::size_t i = 0; i < joints_.size(); ++i)
    out[i] = std::clamp(q[i], joints_[i].lower, joints_[i].upper);
  return out;
}

bool RobotModel::within_limits(const Eigen::VectorXd& q, double tolerance) const {
  if (static_cast<std::size_t>(q.size()) != joints_.size()) return false;
  for (std::size_t i = 0; i < joints_.size(); ++i)
    if (!(q[i] >= joints_[i].lower - tolerance && q[i] <= joints_[i].upper + tolerance)) return false;
  return true;
}

void RobotModel::forward_kinematics(const Eigen::VectorXd& q, LinkPoses& X_RL) const {
  AFFORD_DEMAND(static_cast<std::size_t>(q.size()) == joints_.size());
  X_RL.resize(links_.size());
  X_RL[0].setIdentity();
  for (std::size_t i = 1; i < links_.size(); ++i) {
    const Link& link = links_[i];
    X_RL[i] = X_RL[link.parent] * internals_->X_PJ[i];
    if (link.joint < 0) continue;
    const double value = q[link.joint];
    if (joints_[link.joint].prismatic) {
      X_RL[i].translate(value * internals_->axis[i]);
    } else {
      X_RL[i].rotate(Eigen::AngleAxisd(value, internals_->axis[i]));
    }
  }
}

Eigen::Vector3d RobotModel::center_of_mass(const LinkPoses& X_RL) const {
  AFFORD_DEMAND(X_RL.size() == links_.size());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < links_.size(); ++i) sum += links_[i].mass * (X_RL[i] * links_[i].p_LCm);
  return sum / total_mass_;
}

bool RobotModel::in_self_collision(const LinkPoses& X_RL, std::pair<int, int>* colliding) const {
  return in_self_collision(X_RL, checked_pairs_, colliding);
}

namespace {

// Self-collision over `pairs`, the pose of link l's shape k given by pose_of(l, k, slot): slot 0
// for a pair's first link, 1 for its second (the first's pose stays in use meanwhile).
template <class PoseOf>
bool pairs_collide(const std::vector<Link>& links,
                   const std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometryd>>>& geometry,
                   const std::vector<std::pair<int, int>>& pairs, PoseOf pose_of,
                   std::pair<int, int>* colliding) {
  const fcl::CollisionRequestd request;
  for (const auto& [a, b] : pairs) {
    for (std::size_t i = 0; i < links[a].shapes.size(); ++i) {
      const CollisionShape& sa = links[a].shapes[i];
      const Eigen::Isometry3d& X_RA = pose_of(a, i, 0);
      for (std::size_t j = 0; j < links[b].shapes.size(); ++j) {
        const CollisionShape& sb = links[b].shapes[j];
        const Eigen::Isometry3d& X_RB = pose_of(b, j, 1);
        const double reach = sa.bounding_radius + sb.bounding_radius;
        if ((X_RA.translation() - X_RB.translation()).squaredNorm() > reach * reach) continue;
        fcl::CollisionResultd result;
        if (fcl::collide(geometry[a][i].get(), X_RA, geometry[b][j].get(), X_RB, request, result) > 0) {
          if (colliding) *colliding = {a, b};
          return true;
        }
      }
    }
  }
  return false;
}

}  // namespace

bool RobotModel::in_self_collision(const LinkPoses& X_RL, const std::vector<std::pair<int, int>>& pairs,
                                   std::pair<int, int>* colliding) const {
  AFFORD_DEMAND(X_RL.size() == links_.size());
  Eigen::Isometry3d X_RS[2];
  return pairs_collide(
      links_, internals_->geometry, pairs,
      [&](int l, std::size_t k, int slot) -> const Eigen::Isometry3d& {
        return X_RS[slot] = X_RL[l] * links_[l].shapes[k].X_LS;
      },
      colliding);
}

void RobotModel::shape_poses(const LinkPoses& X_RL, LinkPoses& X_RS) const {
  AFFORD_DEMAND(X_RL.size() == links_.size());
  X_RS.resize(shape_offset_.back());
  for (std::size_t l = 0; l < links_.size(); ++l)
    for (std::size_t k = 0; k < links_[l].shapes.size(); ++k)
      X_RS[shape_offset_[l] + k] = X_RL[l] * links_[l].shapes[k].X_LS;
}

bool RobotModel::shapes_in_self_collision(const LinkPoses& X_RS,
                                          const std::vector<std::pair<int, int>>& pairs,
                                          std::pair<int, int>* colliding) const {
  AFFORD_DEMAND(X_RS.size() == shape_offset_.back());
  return pairs_collide(
      links_, internals_->geometry, pairs,
      [&](int l, std::size_t k, int) -> const Eigen::Isometry3d& { return X_RS[shape_offset_[l] + k]; },
      colliding);
}

double RobotModel::lowest_point(const LinkPoses& X_RL, const std::vector<int>& excluded) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (std::find(excluded.begin(), excluded.end(), static_cast<int>(i)) != excluded.end()) continue;
    for (const CollisionShape& shape : links_[i].shapes) {
      const Eigen::Isometry3d X_RS = X_RL[i] * shape.X_LS;
      const Eigen::Matrix3d& R = X_RS.linear();
      double half_extent_z = 0.0;  // half of the shape's extent along R's z
      switch (shape.type) {
        case CollisionShape::Type::Box:
          half_extent_z =
              0.5 * (std::abs(R(2, 0)) * shape.dimensions.x() + std::abs(R(2, 1)) * shape.dimensions.y() +
                     std::abs(R(2, 2)) * shape.dimensions.z());
          break;
        case CollisionShape::Type::Cylinder: {
          // A cylinder's support in direction z: r * |z x a| + (l/2) |z . a|, a its axis.
          const double along = std::abs(R(2, 2));
          half_extent_z = shape.dimensions.x() * std::sqrt(std::max(0.0, 1.0 - along * along)) +
                          0.5 * shape.dimensions.y() * along;
          break;
        }
        case CollisionShape::Type::Sphere:
          half_extent_z = shape.dimensions.x();
          break;
      }
      lowest = std::min(lowest, X_RS.translation().z() - half_extent_z);
    }
  }
  return lowest;
}

}  // namespace afford::robot
