#include "afford/reach_planner/collision_environment.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <cmath>
#include <limits>
#include <octomap/OcTree.h>
#include <sstream>

#include "afford/common/error.hpp"

namespace afford::reach_planner {
namespace {

bool finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// One environment shape: FCL geometry at X_WS, with a bounding sphere for a cheap pre-test.
struct EnvironmentShape {
  std::uint32_t primitive = 0;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  double bounding_radius = 0.0;
};

std::string describe(const ObstaclePrimitive& p) { return "primitive " + std::to_string(p.id); }

EnvironmentShape make_shape(const ObstaclePrimitive& p, const EnvironmentParams& params) {
  require_input(finite(p.X_WP), describe(p) + ": pose is not finite");
  EnvironmentShape s;
  s.primitive = p.id;
  switch (p.type) {
    case ObstaclePrimitive::Type::Plane: {
      // The polygon's extent in the plane frame, as a box behind the surface (z < 0).
      Eigen::Vector2d lo(-0.5 * p.extents.x(), -0.5 * p.extents.y()), hi = -lo;
      if (!p.boundary.empty()) {
        lo.setConstant(std::numeric_limits<double>::infinity());
        hi = -lo;
        const Eigen::Isometry3d X_PW = p.X_WP.inverse();
        for (const auto& b : p.boundary) {
          require_input(b.allFinite(), describe(p) + ": boundary point is not finite");
          const Eigen::Vector3d q = X_PW * b;
          lo = lo.cwiseMin(q.head<2>());
          hi = hi.cwiseMax(q.head<2>());
        }
      }
      const Eigen::Vector2d size = hi - lo;
      require_input(size.allFinite() && size.minCoeff() > 0.0,
                    describe(p) + ": a plane needs a boundary polygon or positive extents x and y");
      s.geometry = std::make_shared<fcl::Boxd>(size.x(), size.y(), params.plane_thickness);
      const Eigen::Vector2d centre = 0.5 * (lo + hi);
      s.X_WS = p.X_WP * Eigen::Translation3d(centre.x(), centre.y(), -0.5 * params.plane_thickness);
      s.bounding_radius = 0.5 * std::sqrt(size.squaredNorm() + params.plane_thickness * params.plane_thickness);
      break;
    }
    case ObstaclePrimitive::Type::Cylinder: {
      require_input(std::isfinite(p.radius) && p.radius > 0.0, describe(p) + ": cylinder radius must be positive");
      require_input(std::isfinite(p.extents.z()) && p.extents.z() > 0.0,
                    describe(p) + ": cylinder length (extents.z) must be positive");
      s.geometry = std::make_shared<fcl::Cylinderd>(p.radius, p.extents.z());
      s.X_WS = p.X_WP;
      s.bounding_radius = std::hypot(p.radius, 0.5 * p.extents.z());
      break;
    }
    case ObstaclePrimitive::Type::Sphere: {
      require_input(std::isfinite(p.radius) && p.radius > 0.0, describe(p) + ": sphere radius must be positive");
      s.geometry = std::make_shared<fcl::Sphered>(p.radius);
      s.X_WS = Eigen::Isometry3d(Eigen::Translation3d(p.X_WP.translation()));
      s.bounding_radius = p.radius;
      break;
    }
  }
  s.geometry->computeLocalAABB();
  return s;
}

// Distance of a point to a primitive's surface (planes: to the infinite plane).
double surface_distance(const ObstaclePrimitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = p.X_WP.inverse() * x;
  switch (p.type) {
    case ObstaclePrimitive::Type::Plane:
      return std::abs(q.z());
    case ObstaclePrimitive::Type::Cylinder:
      return std::abs(q.head<2>().norm() - p.radius);
    case ObstaclePrimitive::Type::Sphere:
      return std::abs(q.norm() - p.radius);
  }
  return std::numeric_limits<double>::infinity();
}

std::shared_ptr<fcl::CollisionGeometryd> robot_geometry(const robot::CollisionShape& shape) {
  using Type = robot::CollisionShape::Type;
  std::shared_ptr<fcl::CollisionGeometryd> g;
  if (shape.type == Type::Box) {
    g = std::make_shared<fcl::Boxd>(shape.dimensions.x(), shape.dimensions.y(), shape.dimensions.z());
  } else if (shape.type == Type::Cylinder) {
    g = std::make_shared<fcl::Cylinderd>(shape.dimensions.x(), shape.dimensions.y());
  } else {
    g = std::make_shared<fcl::Sphered>(shape.dimensions.x());
  }
  g->computeLocalAABB();
  return g;
}

}  // namespace

struct ObstacleScene::Internals {
  std::vector<EnvironmentShape> shapes;
  std::shared_ptr<const octomap::OcTree> octree;
};

ObstacleScene::ObstacleScene(std::vector<ObstaclePrimitive> primitives, const EnvironmentParams& params)
    : primitives_(std::move(primitives)), params_(params), internals_(std::make_unique<Internals>()) {
  require_input(params_.plane_thickness > 0.0 && params_.contact_radius >= 0.0 && params_.carve_radius >= 0.0 &&
                    params_.contact_margin >= 0.0,
                "environment: plane_thickness must be positive, contact_radius, carve_radius and contact_margin "
                "not negative");
  for (const auto& p : primitives_) internals_->shapes.push_back(make_shape(p, params_));
}

ObstacleScene::~ObstacleScene() = default;
ObstacleScene::ObstacleScene(ObstacleScene&&) noexcept = default;
ObstacleScene& ObstacleScene::operator=(ObstacleScene&&) noexcept = default;

void ObstacleScene::set_occupancy(const std::string& id, double resolution, const std::vector<std::int8_t>& data) {
  require_input(id == "OcTree", "octomap: id '" + id + "' is not supported (expected 'OcTree')");
  require_input(std::isfinite(resolution) && resolution > 0.0,
                "octomap: resolution " + std::to_string(resolution) + " is not a positive number");
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  std::stringstream stream(std::string(data.begin(), data.end()));
  tree->readBinaryData(stream);
  require_input(stream && stream.peek() == std::char_traits<char>::eof(),
                "octomap: binary data of " + std::to_string(data.size()) + " bytes is truncated or has trailing bytes");
  internals_->octree = std::move(tree);
}

bool ObstacleScene::has_occupancy() const { return internals_->octree != nullptr; }

std::size_t ObstacleScene::occupied_voxels() const {
  if (!internals_->octree) return 0;
  std::size_t n = 0;
  for (auto it = internals_->octree->begin_leafs(), end = internals_->octree->end_leafs(); it != end; ++it) {
    n += internals_->octree->isNodeOccupied(*it);
  }
  return n;
}

std::vector<int> subtree_links(const robot::RobotModel& model, int link) {
  std::vector<int> out{link};
  // Links are in topological order: a parent before its children.
  for (std::size_t i = static_cast<std::size_t>(link) + 1; i < model.num_links(); ++i) {
    for (int a = model.links()[i].parent; a >= 0; a = model.links()[a].parent) {
      if (a == link) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

std::vector<int> links_moved_by(const robot::RobotModel& model, const std::vector<int>& joints) {
  std::vector<int> out;
  for (std::size_t i = 0; i < model.num_links(); ++i) {
    for (int a = static_cast<int>(i); a >= 0; a = model.links()[a].parent) {
      const int j = model.links()[a].joint;
      if (j >= 0 && std::find(joints.begin(), joints.end(), j) != joints.end()) {
        out.push_back(static_cast<int>(i));
        break;
      }
    }
  }
  return out;
}

struct CollisionChecker::Impl {
  struct RobotShape {
    int link = -1;
    std::size_t shape = 0;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    int hand = -1;  // index into contact.hands, -1: not a hand link
  };
  std::shared_ptr<const robot::RobotModel> model;
  Eigen::Isometry3d X_WR;
  const ObstacleScene* scene = nullptr;
  std::vector<RobotShape> shapes;
  Contact contact;
  std::vector<bool> contact_primitive;  // per scene shape
  std::shared_ptr<fcl::OcTreed> octree;
};

CollisionChecker::CollisionChecker(std::shared_ptr<const robot::RobotModel> model, const Eigen::Isometry3d& X_WR,
                                   const ObstacleScene& scene, std::vector<int> moving_links, Contact contact)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.model = std::move(model);
  m.X_WR = X_WR;
  m.scene = &scene;
  m.contact = std::move(contact);
  for (int link : moving_links) {
    int hand = -1;
    for (std::size_t h = 0; h < m.contact.hands.size(); ++h) {
      const auto& links = m.contact.hands[h].links;
      if (std::find(links.begin(), links.end(), link) != links.end()) hand = static_cast<int>(h);
    }
    const auto& shapes = m.model->links()[link].shapes;
    for (std::size_t k = 0; k < shapes.size(); ++k) m.shapes.push_back({link, k, robot_geometry(shapes[k]), hand});
  }
  // The target's primitives, and any other the grasp touches: perception may split one surface
  // into several primitives (a valve wheel into plane fragments), and the hand touches them all.
  const auto& env = scene.internals().shapes;
  for (std::size_t e = 0; e < env.size(); ++e) {
    bool touched = std::find(m.contact.primitive_ids.begin(), m.contact.primitive_ids.end(), env[e].primitive) !=
                   m.contact.primitive_ids.end();
    for (const auto& h : m.contact.hands) {
      touched |= (h.grasp_point - env[e].X_WS.translation()).norm() <= env[e].bounding_radius &&
                 surface_distance(scene.primitives()[e], h.grasp_point) <= scene.params().contact_margin;
    }
    if (touched && std::find(m.contact.primitive_ids.begin(), m.contact.primitive_ids.end(), env[e].primitive) ==
                       m.contact.primitive_ids.end())
      m.contact.primitive_ids.push_back(env[e].primitive);
    m.contact_primitive.push_back(touched);
  }
  if (scene.internals().octree) {
    // Carve the target's own surface out of the octree around each grasp: a new tree of the kept
    // occupied leaves (octomap 1.9's deleteNode corrupts trees with pruned inner nodes).
    const auto& source = *scene.internals().octree;
    std::vector<const ObstaclePrimitive*> touched;
    for (const auto& p : scene.primitives()) {
      if (std::find(m.contact.primitive_ids.begin(), m.contact.primitive_ids.end(), p.id) != m.contact.primitive_ids.end())
        touched.push_back(&p);
    }
    const double carve = scene.params().carve_radius, margin = scene.params().contact_margin;
    const auto carved = [&](const Eigen::Vector3d& c, double size) {
      const double half_diagonal = 0.5 * std::sqrt(3.0) * size;
      bool near_grasp = false;
      for (const auto& h : m.contact.hands) near_grasp |= (c - h.grasp_point).norm() <= carve + half_diagonal;
      if (!near_grasp) return false;
      for (const auto* p : touched) {
        if (surface_distance(*p, c) <= margin + half_diagonal) return true;
      }
      return false;
    };
    std::shared_ptr<const octomap::OcTree> tree = scene.internals().octree;
    bool any = false;
    for (auto it = source.begin_leafs(), end = source.end_leafs(); it != end && !any; ++it) {
      any = source.isNodeOccupied(*it) && carved(Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize());
    }
    if (any) {
      auto kept = std::make_shared<octomap::OcTree>(source.getResolution());
      const double res = source.getResolution();
      const float occupied = source.getClampingThresMaxLog();
      for (auto it = source.begin_leafs(), end = source.end_leafs(); it != end; ++it) {
        if (!source.isNodeOccupied(*it)) continue;
        const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
        if (carved(c, it.getSize())) continue;
        const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / res)));
        const Eigen::Vector3d first = c - Eigen::Vector3d::Constant(0.5 * (n - 1) * res);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
              const Eigen::Vector3d p = first + res * Eigen::Vector3d(i, j, k);
              kept->setNodeValue(octomap::point3d(p.x(), p.y(), p.z()), occupied, true);
            }
      }
      kept->updateInnerOccupancy();
      tree = kept;
    }
    m.octree = std::make_shared<fcl::OcTreed>(tree);
    m.octree->computeLocalAABB();
  }
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;

bool CollisionChecker::valid(const Eigen::VectorXd& q, std::string* what) {
  Impl& m = *impl_;
  ++checks_;
  m.model->forward_kinematics(q, X_RL_);
  X_WL_.resize(X_RL_.size());
  for (std::size_t i = 0; i < X_RL_.size(); ++i) X_WL_[i] = m.X_WR * X_RL_[i];
  if (m.model->in_self_collision(X_RL_)) {
    if (what) *what = "self-collision";
    return false;
  }
  // Which hands are at their contact now.
  bool at_contact[2] = {false, false};
  for (std::size_t h = 0; h < m.contact.hands.size() && h < 2; ++h) {
    const auto& hand = m.contact.hands[h];
    at_contact[h] = (X_WL_[hand.tool_link].translation() - hand.grasp_point).norm() <= m.scene->params().contact_radius;
  }
  const auto& env = m.scene->internals().shapes;
  const fcl::CollisionRequestd request;
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  for (const auto& r : m.shapes) {
    const robot::CollisionShape& shape = m.model->links()[r.link].shapes[r.shape];
    const Eigen::Isometry3d X_WS = X_WL_[r.link] * shape.X_LS;
    for (std::size_t e = 0; e < env.size(); ++e) {
      if (r.hand >= 0 && r.hand < 2 && at_contact[r.hand] && m.contact_primitive[e]) continue;
      const double reach = shape.bounding_radius + env[e].bounding_radius;
      if ((X_WS.translation() - env[e].X_WS.translation()).squaredNorm() > reach * reach) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(r.geometry.get(), X_WS, env[e].geometry.get(), env[e].X_WS, request, result) > 0) {
        if (what) *what = m.model->links()[r.link].name + " vs primitive " + std::to_string(env[e].primitive);
        return false;
      }
    }
    if (m.octree) {
      fcl::CollisionResultd result;
      if (fcl::collide(r.geometry.get(), X_WS, m.octree.get(), identity, request, result) > 0) {
        if (what) *what = m.model->links()[r.link].name + " vs occupied voxels";
        return false;
      }
    }
  }
  return true;
}

}  // namespace afford::reach_planner
