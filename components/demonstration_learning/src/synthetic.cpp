#include "afford/demonstration_learning/synthetic.hpp"

#include <cmath>
#include <limits>

#include "afford/common/error.hpp"

namespace afford::demonstration_learning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::Quaterniond from_axes(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
  Eigen::Matrix3d R;
  R << x, y, z;
  return Eigen::Quaterniond(R);
}

// The first hit of the ray p + t a (t >= 0) with the object: distance and outward normal.
bool intersect(const SyntheticObject& o, const Eigen::Vector3d& p, const Eigen::Vector3d& a, double& t_hit,
               Eigen::Vector3d& normal) {
  const Eigen::Vector3d h = 0.5 * o.size;
  t_hit = kInf;
  if (!o.cylinder) {
    double t_enter = -kInf, t_exit = kInf;
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(a[k]) < 1e-12) {
        if (std::abs(p[k]) > h[k]) return false;
        continue;
      }
      double t0 = (-h[k] - p[k]) / a[k], t1 = (h[k] - p[k]) / a[k];
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > t_enter) t_enter = t0, axis = k;
      t_exit = std::min(t_exit, t1);
    }
    if (t_enter > t_exit || t_enter < 0 || axis < 0) return false;
    t_hit = t_enter;
    normal = Eigen::Vector3d::Zero();
    normal[axis] = a[axis] > 0 ? -1.0 : 1.0;
    return true;
  }
  const double r = h.x();
  // Side: |(p + t a)_xy| = r.
  const double A = a.x() * a.x() + a.y() * a.y(), B = 2 * (p.x() * a.x() + p.y() * a.y()),
               C = p.x() * p.x() + p.y() * p.y() - r * r;
  if (A > 1e-12) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      const Eigen::Vector3d q = p + t * a;
      if (t >= 0 && std::abs(q.z()) <= h.z()) {
        t_hit = t;
        normal = Eigen::Vector3d(q.x(), q.y(), 0).normalized();
      }
    }
  }
  // Caps.
  if (std::abs(a.z()) > 1e-12) {
    for (double zc : {h.z(), -h.z()}) {
      const double t = (zc - p.z()) / a.z();
      const Eigen::Vector3d q = p + t * a;
      if (t >= 0 && t < t_hit && q.x() * q.x() + q.y() * q.y() <= r * r) {
        t_hit = t;
        normal = Eigen::Vector3d(0, 0, zc > 0 ? 1.0 : -1.0);
      }
    }
  }
  return t_hit < kInf;
}

bool inside(const SyntheticObject& o, const Eigen::Vector3d& p) {
  const Eigen::Vector3d h = 0.5 * o.size;
  if (o.cylinder) return p.x() * p.x() + p.y() * p.y() < h.x() * h.x() && std::abs(p.z()) < h.z();
  return (p.cwiseAbs() - h).maxCoeff() < 0;
}

Eigen::Quaterniond small_rotation(double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, sigma);
  const Eigen::Vector3d v(g(rng), g(rng), g(rng));
  const double angle = v.norm();
  return angle < 1e-12 ? Eigen::Quaterniond::Identity()
                       : Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle));
}

}  // namespace

Eigen::Matrix2d blob_feature(const SyntheticObject& o, double focal, double depth, double noise,
                             std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, noise);
  const double scale = focal * focal / (depth * depth);
  Eigen::Matrix2d b = Eigen::Matrix2d::Zero();
  b(0, 0) = scale * o.size.y() * o.size.y() / 12.0 * std::exp(g(rng));
  b(1, 1) = scale * o.size.z() * o.size.z() / 12.0 * std::exp(g(rng));
  return b;
}

bool grasp_succeeds(const SyntheticObject& o, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                    const HandModel& hand) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d close = R.col(0), a = R.col(2);
  const Eigen::Vector3d h = 0.5 * o.size;
  if (inside(o, p) || p.z() < -h.z()) return false;  // in the object or under the table
  if (a.z() > 0.5) return false;                     // from below the table
  double t;
  Eigen::Vector3d n;
  if (!intersect(o, p, a, t, n) || t > hand.reach) return false;
  if (-a.dot(n) < std::cos(hand.approach_tolerance)) return false;
  const double aligned = std::cos(hand.closing_tolerance);
  double extent = -1.0;
  if (!o.cylinder) {
    for (int k = 0; k < 3; ++k)
      if (std::abs(n[k]) < 0.5 && std::abs(close[k]) >= aligned) extent = o.size[k];
  } else {
    const bool side = std::abs(n.z()) < 0.5;
    if (std::abs(close.z()) <= std::sin(hand.closing_tolerance)) extent = o.size.x();  // around the diameter
    if (side && std::abs(close.z()) >= aligned) extent = o.size.z();                   // along the axis
  }
  return extent >= hand.min_width && extent <= hand.span;
}

std::vector<PlantedGrasp> planted_grasps(const SyntheticObject& o, const HandModel& hand) {
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d h = 0.5 * o.size;
  std::vector<PlantedGrasp> candidates = {
      // Top, palm down, closing across y or across x.
      {0, Eigen::Vector3d(0, 0, h.z() + hand.standoff), from_axes(Y, X, -Z)},
      {0, Eigen::Vector3d(0, 0, h.z() + hand.standoff), from_axes(X, -Y, -Z)},
      // Front, from the camera side, fingers up, closing across y.
      {1, Eigen::Vector3d(-h.x() - hand.standoff, 0, 0), from_axes(Y, Z, X)},
      // Side, from the right, fingers down, closing across x.
      {2, Eigen::Vector3d(0, -h.y() - hand.standoff, 0), from_axes(X, -Z, Y)},
  };
  std::vector<PlantedGrasp> out;
  for (const auto& c : candidates)
    if (grasp_succeeds(o, c.position, c.orientation, hand)) out.push_back(c);
  return out;
}

std::vector<ObjectFamily> default_families() {
  // Sizes x (depth), y (width), z (height) [m]; what the oracle lets the hand do with each:
  //   can        all three types (top closing either way, around from the front or the side)
  //   tall box   all three (6 and 11 cm sides fit the 13 cm span)
  //   flat box   top closing across its 10 cm width, and front; its 22 cm depth is too long
  return {{"can", true, Eigen::Vector3d(0.07, 0.07, 0.12)},
          {"tall_box", false, Eigen::Vector3d(0.06, 0.11, 0.26)},
          {"flat_box", false, Eigen::Vector3d(0.22, 0.10, 0.05)}};
}

SyntheticObject family_member(const ObjectFamily& family, int index, double jitter, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(1.0 - jitter, 1.0 + jitter);
  SyntheticObject o;
  o.id = family.name + "_" + std::to_string(index);
  o.cylinder = family.cylinder;
  o.size = family.size;
  if (o.cylinder) {
    const double d = u(rng);
    o.size.x() *= d;
    o.size.y() *= d;
    o.size.z() *= u(rng);
  } else {
    for (int k = 0; k < 3; ++k) o.size[k] *= u(rng);
  }
  return o;
}

std::vector<Demonstration> demonstrate(const SyntheticObject& o, const HandModel& hand, int per_type,
                                       double position_sigma, double orientation_sigma, double focal,
                                       double depth, double blob_noise, std::mt19937_64& rng,
                                       std::vector<int>* types) {
  std::vector<Demonstration> out;
  const auto grasps = planted_grasps(o, hand);
  std::normal_distribution<double> g(0.0, position_sigma);
  const Eigen::Matrix2d blob = blob_feature(o, focal, depth, blob_noise, rng);  // one segment per object
  // Each planted type gets `per_type` demonstrations, spread over its variants.
  for (int type = 0; type < 3; ++type) {
    std::vector<const PlantedGrasp*> variants;
    for (const auto& pg : grasps)
      if (pg.type == type) variants.push_back(&pg);
    if (variants.empty()) continue;
    for (int k = 0; k < per_type; ++k) {
      const PlantedGrasp& pg = *variants[k % variants.size()];
      Demonstration d;
      d.object_id = o.id;
      d.blob = blob;
      d.centroid = Eigen::Vector3d(depth, 0, 0);
      d.hand_position = pg.position + Eigen::Vector3d(g(rng), g(rng), g(rng));
      d.hand_orientation = (pg.orientation * small_rotation(orientation_sigma, rng)).normalized();
      out.push_back(d);
      if (types) types->push_back(type);
    }
  }
  return out;
}

SyntheticWorld make_world(const SyntheticWorldParams& p, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  SyntheticWorld world;
  const auto families = default_families();
  const HandModel hand;
  for (std::size_t f = 0; f < families.size(); ++f) {
    for (int i = 0; i < p.train_per_family + p.test_per_family; ++i) {
      const SyntheticObject object = family_member(families[f], i, p.jitter, rng);
      std::vector<int> types;
      const auto d = demonstrate(object, hand, p.per_type, p.position_sigma, p.orientation_sigma, p.focal,
                                 p.depth, p.blob_noise, rng, &types);
      if (i < p.train_per_family) {
        world.train.insert(world.train.end(), d.begin(), d.end());
        for (int t : types) world.planted.push_back(static_cast<int>(f) * 3 + t);
      } else {
        world.test.insert(world.test.end(), d.begin(), d.end());
        world.test_objects.push_back(object);
      }
    }
  }
  return world;
}

namespace {
double hemisphere_radius(const Eigen::Matrix2d& blob, double focal, double depth) {
  // A uniform rectangle of side L has second moment L^2 / 12.
  const double longest = std::sqrt(12.0 * std::max(blob(0, 0), blob(1, 1))) * depth / focal;
  return 0.5 * longest;
}
}  // namespace

std::vector<GraspCandidate> naive_candidates(const Eigen::Matrix2d& blob, double focal, double depth, int n,
                                             std::mt19937_64& rng) {
  const double r = hemisphere_radius(blob, focal, depth);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<GraspCandidate> out;
  for (int k = 0; k < n; ++k) {
    // Uniform on the upper hemisphere: z uniform in [0, 1] (Archimedes), azimuth uniform.
    const double z = u(rng), phi = 2 * M_PI * u(rng), s = std::sqrt(1 - z * z);
    const Eigen::Vector3d dir(s * std::cos(phi), s * std::sin(phi), z);
    const Eigen::Vector3d approach = -dir;  // the palm faces the centroid
    Eigen::Vector3d any = std::abs(approach.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    Eigen::Vector3d x = approach.cross(any).normalized();
    const double roll = 2 * M_PI * u(rng);
    x = Eigen::AngleAxisd(roll, approach) * x;
    GraspCandidate c;
    c.position = r * dir;
    c.orientation = from_axes(x, approach.cross(x), approach);
    out.push_back(c);
  }
  return out;
}

double naive_log_likelihood(const Demonstration& d, double focal, double depth, int orientations,
                            double radial_sigma) {
  // Positions on the upper hemisphere of radius r blurred by radial_sigma: radially
  // N(rho; r, sigma); over directions uniform above the equator, fading out below it over sigma
  // (Phi(z / sigma)), so a grasp at the equator is not impossible. Orientation features uniform.
  const double r = hemisphere_radius(d.blob, focal, depth);
  const double rho = std::max(d.hand_position.norm(), 1e-6);
  const double radial =
      -0.5 * std::pow((rho - r) / radial_sigma, 2) - std::log(radial_sigma * std::sqrt(2 * M_PI));
  const double below = 0.5 * std::erfc(-d.hand_position.z() / (radial_sigma * std::sqrt(2.0)));
  return radial + std::log(std::max(below, 1e-300)) - std::log(2 * M_PI * rho * rho) -
         std::log(static_cast<double>(orientations));
}

}  // namespace afford::demonstration_learning
