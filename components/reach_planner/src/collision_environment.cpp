#include "afford/reach_planner/collision_environment.hpp"

#include <fcl/geometry/octree/octree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <octomap/OcTree.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "afford/common/error.hpp"
#include "afford/robot/collision_geometry.hpp"

namespace afford::reach_planner {
namespace {

bool finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

// One environment shape: FCL geometry at X_WS, with a bounding sphere for a cheap pre-test.
struct EnvironmentShape {
  std::uint32_t primitive = 0;
  std::size_t index = 0;  // of its primitive in ObstacleScene::primitives()
  bool plane = false;     // a plane's box is moved behind the surface, away from the robot, per checker
  bool weak = false;      // a plane whose planar score is below min_planar_score
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  double bounding_radius = 0.0;
};

std::string describe(const ObstaclePrimitive& p) { return "primitive " + std::to_string(p.id); }

// A rectangle in the plane: centre, edge lengths along its axes, and its x axis' angle.
struct Rectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero(), size = Eigen::Vector2d::Zero();
  double angle = 0.0;
};

// Andrew's monotone chain: the convex hull, counter-clockwise.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], points[i - 1]) <= 0) --k;
    hull[k++] = points[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

// The smallest-area rectangle holding the points: one of its sides lies on a hull edge.
Rectangle minimum_area_rectangle(const std::vector<Eigen::Vector2d>& points) {
  const std::vector<Eigen::Vector2d> hull = convex_hull(points);
  Rectangle best;
  double best_area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (edge.norm() < 1e-12) continue;
    const Eigen::Vector2d u = edge.normalized(), v(-u.y(), u.x());
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& q : hull) {
      const Eigen::Vector2d c(q.dot(u), q.dot(v));
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    const Eigen::Vector2d size = hi - lo;
    if (size.x() * size.y() < best_area) {
      best_area = size.x() * size.y();
      const Eigen::Vector2d mid = 0.5 * (lo + hi);
      best.centre = mid.x() * u + mid.y() * v;
      best.size = size;
      best.angle = std::atan2(u.y(), u.x());
    }
  }
  return best;
}

// A torus as kTorusSegments capsules along its centre circle, each the tube's radius thick and
// as long as a chord: their union holds the tube and bulges out of it by at most
// R (1 - cos(pi / N)) = 1.5 mm at R = 18 cm, N = 24.
constexpr int kTorusSegments = 24;

void add_torus(const ObstaclePrimitive& p, std::size_t index, std::vector<EnvironmentShape>& out) {
  require_input(std::isfinite(p.radius) && std::isfinite(p.minor_radius) && p.minor_radius > 0.0 &&
                    p.radius > p.minor_radius,
                describe(p) + ": a torus needs a tube radius > 0 below its major radius");
  const double chord = 2.0 * p.radius * std::sin(M_PI / kTorusSegments);
  for (int k = 0; k < kTorusSegments; ++k) {
    const double phi = 2.0 * M_PI * (k + 0.5) / kTorusSegments;
    EnvironmentShape s;
    s.primitive = p.id;
    s.index = index;
    s.geometry = std::make_shared<fcl::Capsuled>(p.minor_radius, chord);
    // In X_WP (z = the torus's axis), the segment's centre lies at angle phi in the xy plane and
    // its capsule's axis (z) along the tangent.
    const Eigen::Vector3d radial(std::cos(phi), std::sin(phi), 0.0),
        tangent(-std::sin(phi), std::cos(phi), 0.0);
    Eigen::Matrix3d R;
    R.col(2) = tangent;
    R.col(0) = radial;
    R.col(1) = tangent.cross(radial);
    s.X_WS = p.X_WP * Eigen::Translation3d(p.radius * std::cos(M_PI / kTorusSegments) * radial) *
             Eigen::Quaterniond(R);
    s.bounding_radius = 0.5 * chord + p.minor_radius;
    s.geometry->computeLocalAABB();
    out.push_back(std::move(s));
  }
}

EnvironmentShape make_shape(const ObstaclePrimitive& p, const EnvironmentParams& params) {
  require_input(finite(p.X_WP), describe(p) + ": pose is not finite");
  EnvironmentShape s;
  s.primitive = p.id;
  switch (p.type) {
    case ObstaclePrimitive::Type::Plane: {
      // The polygon's extent in the plane as its minimum-area bounding rectangle (a rectangle
      // aligned with perception's principal axes overhangs a square table's edges by up to a
      // fifth of its size), as a box centred on the surface here; each CollisionChecker moves it
      // behind the surface, to the side away from the robot (normals need not point to the free
      // side).
      std::vector<Eigen::Vector2d> points;
      const Eigen::Isometry3d X_PW = p.X_WP.inverse();
      for (const auto& b : p.boundary) {
        require_input(b.allFinite(), describe(p) + ": boundary point is not finite");
        points.push_back((X_PW * b).head<2>());
      }
      if (points.empty()) {
        const Eigen::Vector2d h(0.5 * p.extents.x(), 0.5 * p.extents.y());
        points = {-h, Eigen::Vector2d(h.x(), -h.y()), h, Eigen::Vector2d(-h.x(), h.y())};
      }
      const Rectangle r = minimum_area_rectangle(points);
      require_input(r.size.allFinite() && r.size.minCoeff() > 0.0,
                    describe(p) + ": a plane needs a boundary polygon or positive extents x and y");
      s.geometry = std::make_shared<fcl::Boxd>(r.size.x(), r.size.y(), params.plane_thickness);
      s.X_WS = p.X_WP * Eigen::Translation3d(r.centre.x(), r.centre.y(), 0.0) *
               Eigen::AngleAxisd(r.angle, Eigen::Vector3d::UnitZ());
      s.bounding_radius =
          0.5 * std::sqrt(r.size.squaredNorm() + params.plane_thickness * params.plane_thickness);
      s.plane = true;
      s.weak = p.planar_score < params.min_planar_score;
      break;
    }
    case ObstaclePrimitive::Type::Cylinder: {
      require_input(std::isfinite(p.radius) && p.radius > 0.0,
                    describe(p) + ": cylinder radius must be positive");
      require_input(std::isfinite(p.extents.z()) && p.extents.z() > 0.0,
                    describe(p) + ": cylinder length (extents.z) must be positive");
      s.geometry = std::make_shared<fcl::Cylinderd>(p.radius, p.extents.z());
      s.X_WS = p.X_WP;
      s.bounding_radius = std::hypot(p.radius, 0.5 * p.extents.z());
      break;
    }
    case ObstaclePrimitive::Type::Sphere: {
      require_input(std::isfinite(p.radius) && p.radius > 0.0,
                    describe(p) + ": sphere radius must be positive");
      s.geometry = std::make_shared<fcl::Sphered>(p.radius);
      s.X_WS = Eigen::Isometry3d(Eigen::Translation3d(p.X_WP.translation()));
      s.bounding_radius = p.radius;
      break;
    }
    case ObstaclePrimitive::Type::Torus:
      throw InvalidInput(describe(p) + ": a torus is made of capsules (add_torus)");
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
    case ObstaclePrimitive::Type::Torus:
      return std::abs(std::hypot(q.head<2>().norm() - p.radius, q.z()) - p.minor_radius);
  }
  return std::numeric_limits<double>::infinity();
}

// Distance from x (in the shape's frame) to a robot collision shape, 0 inside.
double shape_distance(const robot::CollisionShape& shape, const Eigen::Vector3d& x) {
  using Type = robot::CollisionShape::Type;
  const Eigen::Vector3d& d = shape.dimensions;
  if (shape.type == Type::Box) return ((x.cwiseAbs() - 0.5 * d).cwiseMax(0.0)).norm();
  if (shape.type == Type::Cylinder) {
    const double radial = std::max(0.0, x.head<2>().norm() - d.x());
    const double axial = std::max(0.0, std::abs(x.z()) - 0.5 * d.y());
    return std::hypot(radial, axial);
  }
  return std::max(0.0, x.norm() - d.x());
}

}  // namespace

ObstaclePrimitive to_obstacle(const domain::Primitive& p) {
  ObstaclePrimitive out;
  out.id = p.id;
  out.X_WP = p.pose.isometry();
  out.extents = p.extents;
  const auto& q = p.parameters;
  switch (p.type) {
    case domain::Primitive::Type::Plane:
      out.type = ObstaclePrimitive::Type::Plane;
      out.planar_score = p.planar;
      out.boundary = p.boundary;
      break;
    case domain::Primitive::Type::Cylinder:
      out.type = ObstaclePrimitive::Type::Cylinder;
      out.radius = q.at(6);
      break;
    case domain::Primitive::Type::Sphere:
      out.type = ObstaclePrimitive::Type::Sphere;
      out.radius = q.at(3);
      out.X_WP.translation() = Eigen::Vector3d(q.at(0), q.at(1), q.at(2));
      break;
    case domain::Primitive::Type::Torus:
      out.type = ObstaclePrimitive::Type::Torus;
      out.radius = q.at(6);
      out.minor_radius = q.at(7);
      out.X_WP.translation() = Eigen::Vector3d(q.at(0), q.at(1), q.at(2));
      break;
  }
  return out;
}

struct ObstacleScene::Internals {
  std::vector<EnvironmentShape> shapes;
  std::shared_ptr<const octomap::OcTree> octree;
};

ObstacleScene::ObstacleScene(std::vector<ObstaclePrimitive> primitives, const EnvironmentParams& params)
    : primitives_(std::move(primitives)), params_(params), internals_(std::make_unique<Internals>()) {
  require_input(
      params_.plane_thickness > 0.0 && params_.contact_radius >= 0.0 && params_.carve_radius >= 0.0 &&
          params_.contact_margin >= 0.0,
      "environment: plane_thickness must be positive, contact_radius, carve_radius and contact_margin "
      "not negative");
  require_input(std::isfinite(params_.self_filter_padding),
                "environment: self_filter_padding must be a number (negative turns the self-filter off)");
  for (std::size_t k = 0; k < primitives_.size(); ++k) {
    if (primitives_[k].type == ObstaclePrimitive::Type::Torus) {
      add_torus(primitives_[k], k, internals_->shapes);
    } else {
      internals_->shapes.push_back(make_shape(primitives_[k], params_));
      internals_->shapes.back().index = k;
    }
  }
}

ObstacleScene::~ObstacleScene() = default;
ObstacleScene::ObstacleScene(ObstacleScene&&) noexcept = default;
ObstacleScene& ObstacleScene::operator=(ObstacleScene&&) noexcept = default;

void ObstacleScene::set_occupancy(const std::string& id, double resolution,
                                  const std::vector<std::int8_t>& data) {
  require_input(id == "OcTree", "octomap: id '" + id + "' is not supported (expected 'OcTree')");
  require_input(std::isfinite(resolution) && resolution > 0.0,
                "octomap: resolution " + std::to_string(resolution) + " is not a positive number");
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  std::stringstream stream(std::string(data.begin(), data.end()));
  tree->readBinaryData(stream);
  require_input(
      stream && stream.peek() == std::char_traits<char>::eof(),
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
  double padding = 0.0;
  const ObstacleScene* scene = nullptr;
  std::vector<RobotShape> shapes;
  // The checked self-collision pairs with a moving link: a pair of links that both stand still
  // keeps its start poses.
  std::vector<std::pair<int, int>> self_pairs;
  Contact contact;
  std::vector<bool> contact_primitive;  // per scene shape
  // Where the robot already touches the scene in the start configuration (a hand left on the
  // wall by the plan before): per robot shape, the scene shapes it collides with there, exempt
  // while the shape stays within contact_radius of its start position, so that a plan can leave
  // the contact it starts in. Empty without a start configuration.
  std::vector<std::vector<std::size_t>> start_touching;
  std::vector<Eigen::Vector3d> start_position;  // per robot shape, world
  // The scene shapes a moving link can reach (bounding spheres within the links' reach of the
  // root): the per-request broad phase, built once.
  std::vector<std::size_t> reachable;
  robot::LinkPoses X_RS;  // scratch: the robot's shape poses in R
  std::vector<Eigen::Isometry3d, Eigen::aligned_allocator<Eigen::Isometry3d>> X_WS;  // per scene shape
  std::shared_ptr<fcl::OcTreed> octree;
  std::shared_ptr<const octomap::OcTree> tree;  // the (carved) voxels octree wraps

  // The constructor's stages.
  void add_moving_links(const std::vector<int>& moving_links);
  void place_scene_shapes(const ObstacleScene& scene);
  void select_reachable(const ObstacleScene& scene, double reach);
  void record_start_contacts(const ObstacleScene& scene);
  void carve_octree(const ObstacleScene& scene, double reach);

  // Coarse cells (kCell edge) holding an occupied voxel, as a dense grid over the box the moving
  // links can reach: one lookup per cell rules out most spheres before octomap's key-range
  // iteration does. Spheres reaching outside the box are left to octomap.
  static constexpr double kCell = 0.16;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();
  Eigen::Array3i grid_size = Eigen::Array3i::Zero();
  std::vector<bool> cells;
  std::size_t cell_index(const Eigen::Array3i& c) const {
    return (static_cast<std::size_t>(c.z()) * grid_size.y() + c.y()) * grid_size.x() + c.x();
  }
  void index_cells(const Eigen::Vector3d& centre, double radius) {
    grid_origin = centre - Eigen::Vector3d::Constant(radius);
    grid_size = Eigen::Array3i::Constant(static_cast<int>(std::ceil(2.0 * radius / kCell)) + 1);
    cells.assign(static_cast<std::size_t>(grid_size.prod()), false);
    for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
      if (!tree->isNodeOccupied(*it)) continue;
      const double h = 0.5 * it.getSize();
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      const Eigen::Array3i lo = (((c.array() - h) - grid_origin.array()) / kCell).floor().cast<int>().max(0);
      const Eigen::Array3i hi =
          (((c.array() + h) - grid_origin.array()) / kCell).floor().cast<int>().min(grid_size - 1);
      for (int z = lo.z(); z <= hi.z(); ++z)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int x = lo.x(); x <= hi.x(); ++x) cells[cell_index({x, y, z})] = true;
    }
  }
  bool cells_near(const Eigen::Vector3d& c, double r) const {
    const Eigen::Array3i lo = (((c.array() - r) - grid_origin.array()) / kCell).floor().cast<int>();
    const Eigen::Array3i hi = (((c.array() + r) - grid_origin.array()) / kCell).floor().cast<int>();
    if ((lo < 0).any() || (hi >= grid_size).any()) return true;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x)
          if (cells[cell_index({x, y, z})]) return true;
    return false;
  }

  // Whether an occupied voxel overlaps the sphere: the coarse cells first, then octomap's
  // key-range iteration over the sphere's box — far cheaper than FCL's traversal of the whole
  // tree, which only runs then.
  bool voxels_near(const Eigen::Vector3d& c, double r) const {
    if (!cells_near(c, r)) return false;
    const octomap::point3d lo(c.x() - r, c.y() - r, c.z() - r), hi(c.x() + r, c.y() + r, c.z() + r);
    for (auto it = tree->begin_leafs_bbx(lo, hi), end = tree->end_leafs_bbx(); it != end; ++it) {
      if (!tree->isNodeOccupied(*it)) continue;
      const double h = 0.5 * it.getSize();
      const Eigen::Vector3d v(it.getX(), it.getY(), it.getZ());
      const Eigen::Vector3d d = ((c - v).cwiseAbs() - Eigen::Vector3d::Constant(h)).cwiseMax(0.0);
      if (d.squaredNorm() <= r * r) return true;
    }
    return false;
  }
};

CollisionChecker::CollisionChecker(std::shared_ptr<const robot::RobotModel> model,
                                   const Eigen::Isometry3d& X_WR, const ObstacleScene& scene,
                                   std::vector<int> moving_links, Contact contact, double padding)
    : impl_(std::make_unique<Impl>()) {
  require_input(padding >= 0.0 && std::isfinite(padding), "collision checker: padding must not be negative");
  Impl& m = *impl_;
  m.model = std::move(model);
  m.X_WR = X_WR;
  m.padding = padding;
  m.scene = &scene;
  m.contact = std::move(contact);
  m.add_moving_links(moving_links);
  m.place_scene_shapes(scene);
  double reach = 0.0;
  for (int link : moving_links) reach = std::max(reach, m.model->link_reach(link));
  m.select_reachable(scene, reach);
  if (static_cast<std::size_t>(m.contact.robot_configuration.size()) == m.model->num_joints() &&
      m.contact.robot_configuration.allFinite()) {
    m.record_start_contacts(scene);
  }
  if (scene.internals().octree) m.carve_octree(scene, reach);
}

// The moving links' shapes (each with the hand it belongs to) and the self-collision pairs with
// a moving link.
void CollisionChecker::Impl::add_moving_links(const std::vector<int>& moving_links) {
  for (int link : moving_links) {
    int hand = -1;
    for (std::size_t h = 0; h < contact.hands.size(); ++h) {
      const auto& links = contact.hands[h].links;
      if (std::find(links.begin(), links.end(), link) != links.end()) hand = static_cast<int>(h);
    }
    const auto& link_shapes = model->links()[link].shapes;
    for (std::size_t k = 0; k < link_shapes.size(); ++k)
      shapes.push_back({link, k, robot::grown_geometry(link_shapes[k], padding), hand});
  }
  std::vector<bool> moves(model->num_links(), false);
  for (int link : moving_links) moves.at(static_cast<std::size_t>(link)) = true;
  for (const auto& pair : model->checked_link_pairs())
    if (moves[pair.first] || moves[pair.second]) self_pairs.push_back(pair);
}

// The target's primitives, and any other the grasp touches: perception may split one surface
// into several primitives (a valve wheel into plane fragments), and the hand touches them all. A
// primitive made of several shapes (a torus) is touched when one of them is. Each scene shape's
// pose: a plane's box lies on the far side of the surface from the robot's root.
void CollisionChecker::Impl::place_scene_shapes(const ObstacleScene& scene) {
  const auto& env = scene.internals().shapes;
  std::vector<bool> touched_primitive(scene.primitives().size(), false);
  for (std::size_t e = 0; e < env.size(); ++e) {
    bool touched = std::find(contact.primitive_ids.begin(), contact.primitive_ids.end(), env[e].primitive) !=
                   contact.primitive_ids.end();
    for (const auto& h : contact.hands) {
      touched = touched || ((h.grasp_point - env[e].X_WS.translation()).norm() <= env[e].bounding_radius &&
                            surface_distance(scene.primitives()[env[e].index], h.grasp_point) <=
                                scene.params().contact_margin);
    }
    if (touched) touched_primitive[env[e].index] = true;
  }
  for (std::size_t e = 0; e < env.size(); ++e) {
    const bool touched = touched_primitive[env[e].index];
    if (touched && std::find(contact.primitive_ids.begin(), contact.primitive_ids.end(), env[e].primitive) ==
                       contact.primitive_ids.end())
      contact.primitive_ids.push_back(env[e].primitive);
    contact_primitive.push_back(touched);
    Eigen::Isometry3d X = env[e].X_WS;
    if (env[e].plane) {
      const Eigen::Vector3d n = X.linear().col(2);
      const double side = n.dot(X_WR.translation() - X.translation()) >= 0.0 ? -1.0 : 1.0;
      X.translation() += side * 0.5 * scene.params().plane_thickness * n;
    }
    X_WS.push_back(X);
  }
}

void CollisionChecker::Impl::select_reachable(const ObstacleScene& scene, double reach) {
  const auto& env = scene.internals().shapes;
  for (std::size_t e = 0; e < env.size(); ++e) {
    const double within = reach + padding + env[e].bounding_radius;
    if ((X_WS[e].translation() - X_WR.translation()).squaredNorm() <= within * within) reachable.push_back(e);
  }
}

// Where the robot touches the scene in the contact's start configuration (none: no exemptions).
void CollisionChecker::Impl::record_start_contacts(const ObstacleScene& scene) {
  const auto& env = scene.internals().shapes;
  robot::LinkPoses X_RL, X_RS_start;
  model->forward_kinematics(contact.robot_configuration, X_RL);
  model->shape_poses(X_RL, X_RS_start);
  const fcl::CollisionRequestd request;
  bool any = false;
  start_touching.resize(shapes.size());
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    const auto& r = shapes[i];
    const Eigen::Isometry3d X_WS_r = X_WR * X_RS_start[model->shape_offset(r.link) + r.shape];
    start_position.push_back(X_WS_r.translation());
    const double radius = model->links()[r.link].shapes[r.shape].bounding_radius + padding;
    for (const std::size_t e : reachable) {
      const double within = radius + env[e].bounding_radius;
      if ((X_WS_r.translation() - X_WS[e].translation()).squaredNorm() > within * within) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(r.geometry.get(), X_WS_r, env[e].geometry.get(), X_WS[e], request, result) > 0) {
        start_touching[i].push_back(e);
        any = true;
      }
    }
  }
  if (!any) start_touching.clear();
}

// Carve the target's own surface out of the octree around each grasp, and the robot's own
// image: a new tree of the kept occupied leaves (octomap 1.9's deleteNode corrupts trees with
// pruned inner nodes).
void CollisionChecker::Impl::carve_octree(const ObstacleScene& scene, double reach) {
  const auto& source = *scene.internals().octree;
  struct SelfShape {
    const robot::CollisionShape* shape;
    Eigen::Isometry3d X_SW;  // world -> shape frame
    Eigen::Vector3d centre;  // world
  };
  std::vector<SelfShape, Eigen::aligned_allocator<SelfShape>> self;
  const double self_padding = scene.params().self_filter_padding;
  if (self_padding >= 0.0 && contact.robot_configuration.size() > 0) {
    require_input(static_cast<std::size_t>(contact.robot_configuration.size()) == model->num_joints() &&
                      contact.robot_configuration.allFinite(),
                  "collision checker: the robot configuration for the self-filter must have one finite "
                  "value per joint");
    robot::LinkPoses X_RL;
    model->forward_kinematics(contact.robot_configuration, X_RL);
    for (std::size_t l = 0; l < X_RL.size(); ++l) {
      for (const auto& shape : model->links()[l].shapes) {
        const Eigen::Isometry3d X_WS = X_WR * X_RL[l] * shape.X_LS;
        self.push_back({&shape, X_WS.inverse(), X_WS.translation()});
      }
    }
  }
  const auto robot_image = [&](const Eigen::Vector3d& c, double half_diagonal) {
    for (const auto& s : self) {
      const double reach = s.shape->bounding_radius + self_padding + half_diagonal;
      if ((c - s.centre).squaredNorm() > reach * reach) continue;
      if (shape_distance(*s.shape, s.X_SW * c) <= self_padding + half_diagonal) return true;
    }
    return false;
  };
  std::vector<const ObstaclePrimitive*> touched;
  for (const auto& p : scene.primitives()) {
    if (std::find(contact.primitive_ids.begin(), contact.primitive_ids.end(), p.id) !=
        contact.primitive_ids.end())
      touched.push_back(&p);
  }
  const double carve = scene.params().carve_radius, margin = scene.params().contact_margin;
  const auto carved = [&](const Eigen::Vector3d& c, double size) {
    const double half_diagonal = 0.5 * std::sqrt(3.0) * size;
    if (robot_image(c, half_diagonal)) return true;
    bool near_grasp = false;
    for (const auto& h : contact.hands) near_grasp |= (c - h.grasp_point).norm() <= carve + half_diagonal;
    if (!near_grasp) return false;
    for (const auto* p : touched) {
      if (surface_distance(*p, c) <= margin + half_diagonal) return true;
    }
    return false;
  };
  // The voxels kept: those in the box the moving links reach (with room for a copy's larger
  // padding) that are not carved, as a new tree; voxels beyond the links' reach cost nothing
  // per check.
  const double box = reach + padding + 0.25;
  const Eigen::Vector3d centre = X_WR.translation();
  const octomap::point3d lo(centre.x() - box, centre.y() - box, centre.z() - box);
  const octomap::point3d hi(centre.x() + box, centre.y() + box, centre.z() + box);
  auto tree = std::make_shared<octomap::OcTree>(source.getResolution());
  const double res = source.getResolution();
  const float occupied = source.getClampingThresMaxLog();
  for (auto it = source.begin_leafs_bbx(lo, hi), end = source.end_leafs_bbx(); it != end; ++it) {
    if (!source.isNodeOccupied(*it)) continue;
    const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
    if (carved(c, it.getSize())) continue;
    const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / res)));
    const Eigen::Vector3d first = c - Eigen::Vector3d::Constant(0.5 * (n - 1) * res);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d p = first + res * Eigen::Vector3d(i, j, k);
          tree->setNodeValue(octomap::point3d(p.x(), p.y(), p.z()), occupied, true);
        }
  }
  tree->updateInnerOccupancy();
  this->tree = tree;
  index_cells(centre, box);
  octree = std::make_shared<fcl::OcTreed>(tree);
  octree->computeLocalAABB();
}

CollisionChecker::CollisionChecker(const CollisionChecker& other, double padding)
    : impl_(std::make_unique<Impl>(*other.impl_)) {
  require_input(padding >= 0.0 && std::isfinite(padding), "collision checker: padding must not be negative");
  impl_->padding = padding;
  for (auto& r : impl_->shapes)
    r.geometry = robot::grown_geometry(impl_->model->links()[r.link].shapes[r.shape], padding);
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;

bool CollisionChecker::valid(const Eigen::VectorXd& q, std::string* what) {
  Impl& m = *impl_;
  ++checks_;
  // Forward kinematics and the shapes' poses once per state, for self-collision and the scene.
  m.model->forward_kinematics(q, X_RL_);
  m.model->shape_poses(X_RL_, m.X_RS);
  std::pair<int, int> pair;
  if (m.model->shapes_in_self_collision(m.X_RS, m.self_pairs, what ? &pair : nullptr)) {
    if (what)
      *what =
          "self-collision " + m.model->links()[pair.first].name + " vs " + m.model->links()[pair.second].name;
    return false;
  }
  // Which hands are at their contact now.
  bool at_contact[2] = {false, false};
  for (std::size_t h = 0; h < m.contact.hands.size() && h < 2; ++h) {
    const auto& hand = m.contact.hands[h];
    at_contact[h] = (m.X_WR * X_RL_[hand.tool_link].translation() - hand.grasp_point).norm() <=
                    m.scene->params().contact_radius;
  }
  const auto& env = m.scene->internals().shapes;
  const fcl::CollisionRequestd request;
  const Eigen::Isometry3d identity = Eigen::Isometry3d::Identity();
  const double contact_radius2 = m.scene->params().contact_radius * m.scene->params().contact_radius;
  for (std::size_t i = 0; i < m.shapes.size(); ++i) {
    const auto& r = m.shapes[i];
    const robot::CollisionShape& shape = m.model->links()[r.link].shapes[r.shape];
    const Eigen::Isometry3d X_WS = m.X_WR * m.X_RS[m.model->shape_offset(r.link) + r.shape];
    const std::vector<std::size_t>* touching_at_start =
        !m.start_touching.empty() && !m.start_touching[i].empty() &&
                (X_WS.translation() - m.start_position[i]).squaredNorm() <= contact_radius2
            ? &m.start_touching[i]
            : nullptr;
    for (const std::size_t e : m.reachable) {
      if (r.hand >= 0 && r.hand < 2 && at_contact[r.hand] && m.contact_primitive[e]) continue;
      if (touching_at_start != nullptr &&
          std::find(touching_at_start->begin(), touching_at_start->end(), e) != touching_at_start->end())
        continue;
      if (env[e].weak && m.octree) continue;  // its points are voxels
      const double reach = shape.bounding_radius + m.padding + env[e].bounding_radius;
      if ((X_WS.translation() - m.X_WS[e].translation()).squaredNorm() > reach * reach) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(r.geometry.get(), X_WS, env[e].geometry.get(), m.X_WS[e], request, result) > 0) {
        if (what) {
          const Eigen::Vector3d c = m.X_WS[e].translation();
          char where[96];
          std::snprintf(where, sizeof(where), " (%s at %.2f %.2f %.2f)", env[e].plane ? "plane" : "shape",
                        c.x(), c.y(), c.z());
          *what = m.model->links()[r.link].name + " vs primitive " + std::to_string(env[e].primitive) + where;
        }
        return false;
      }
    }
    if (m.octree && m.voxels_near(X_WS.translation(), shape.bounding_radius + m.padding)) {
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
